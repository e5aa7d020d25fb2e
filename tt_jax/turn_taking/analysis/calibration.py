"""Calibration sweeps: short evolutions of config variants over a few seeds, each scored by the targets of
the turn-taking issue (turn performance, role switches, turn share), so that open parameters are chosen by
experiment. `tt-jax calibrate` is its command line; `docs/calibration.md` reports the sweeps.

A sweep file is JSON: {"base": {section: {field: value}}, "variants": {name: {section: {field: value}}}}.
Every variant is the default config, then `base`, then its own changes. Runs go to OUT/<variant>/seed<N> and
are resumed when the sweep is started again, so an interrupted sweep loses at most one archive step per run.
"""

from __future__ import annotations

import json
from pathlib import Path

import jax
import numpy as np

from tt_jax.config import ConfigError
from tt_jax.run import archive
from tt_jax.run.evolve import evolve_many
from tt_jax.run import select
from tt_jax.study import decision
from tt_jax.turn_taking.analysis import prediction, targets
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.config import Config


def load_sweep(path) -> tuple[Config, dict[str, Config]]:
    """(base config, {variant name: config}) from a sweep file."""
    try:
        data = json.loads(Path(path).read_text())
    except OSError as err:
        raise ConfigError(f"cannot read sweep file {path}: {err.strerror}") from None
    except json.JSONDecodeError as err:
        raise ConfigError(f"sweep file {path} is not valid JSON ({err.msg} at line {err.lineno})") from None
    if not isinstance(data, dict) or set(data) - {"base", "variants"} or not isinstance(data.get("variants"), dict):
        raise ConfigError(f"sweep file {path} must be an object with 'variants' (and optionally 'base')")
    base = Config().replace(**data.get("base", {}))
    variants = {}
    for name, changes in data["variants"].items():
        if not name.replace("_", "").replace("-", "").replace(".", "").isalnum():
            raise ConfigError(f"variant name {name!r} must be letters, digits, '_', '-' or '.' (it names a folder)")
        variants[name] = base.replace(**changes)
    return base, variants


def score_run(path, window: int = 50, steps: int = 1000) -> dict:
    """A finished run's outcome: the targets of its last generation (`targets.measure`: the noisy turn
    performance over the last `window` generations and the final best pair's noise-free game of `steps`
    steps), with the best turn performance reached and the last generations' switches and holding times."""
    run = archive.open_run(path)
    last = len(run.generations) - 1
    m = targets.measure(run, last, window, steps)
    h = run.history()
    recent = slice(max(0, last + 1 - window), None)
    return dict(
        seed=m["seed"],
        generations=last + 1,
        window_generations=m["window_generations"],  # the generations behind the noisy means (fewer: a short run)
        pair_turn_performance=m["turn_performance"],
        best_pair_turn_performance=float(np.max(h["pair_turn_performance"])),
        pair_switches=float(np.mean(h["pair_switches"][recent])),
        pair_mean_hold=float(np.mean(h["pair_mean_hold"][recent])),
        **{k: m[k] for k in ("noise_free_turn_performance", "noise_free_switches", "noise_free_turn_share_a",
                             "noise_free_mean_hold")},
        turn_taking=bool(targets.takes_turns(m["noise_free_switches"], m["noise_free_turn_share_a"])),
        **prediction_skill(run, last, steps),
    )


def prediction_skill(run, generation: int, steps: int = 1000) -> dict:
    """Skill of both agents of the generation's best pair against persistence, overall and on the bearing
    neuron y_1, in their noise-free game (`analysis.prediction.skill`); `predicts`: both overall skills > 0."""
    a, b = run.best_pair(generation)
    trace = replay.play_pairs(a[None], b[None], jax.random.split(jax.random.PRNGKey(0), 1), np.zeros(1, np.float32),
                              run.config, steps, record=True)
    out = {}
    for who in ("a", "b"):
        s = prediction.skill(
            np.asarray(getattr(trace, f"prediction_{who}")), np.asarray(getattr(trace, f"inputs_{who}"))
        )
        out[f"skill_{who}"] = float(s["persistence"]["all"][0])
        out[f"skill_bearing_{who}"] = float(s["persistence"]["per_neuron"][0][0])
        out[f"prediction_mse_{who}"] = float(np.sum(s["agent_mse"][0]))
    out["predicts"] = bool(out["skill_a"] > 0 and out["skill_b"] > 0)  # a nan (undefined) skill beats nothing
    return out


def run_variant(name: str, config: Config, seeds, out: Path, on_generation=None) -> list[dict]:
    outs = [out / name / f"seed{s}" for s in seeds]
    started = [archive.is_run(o) for o in outs]
    if any(started) and not all(started):
        raise ConfigError(f"some runs of variant {name} in {out} exist and some do not; delete {out / name}")
    results = evolve_many(outs, config=config, seeds=list(seeds), resume=all(started), on_generation=on_generation)
    if results[0].interrupted:  # scored only when complete; started again, the sweep resumes these runs
        raise KeyboardInterrupt
    return [score_run(o) for o in outs]


def markdown_table(results: dict[str, list[dict]]) -> str:
    """One row per variant and seed."""
    head = ("| variant | seed | gens | tp (last 50, noisy) | max tp | switches (noisy) | hold | tp (noise-free 1000) "
            "| switches | share A | turn-taking | skill A | skill B | predicts |")
    lines = [head, "|" + "---|" * 14]
    for name, rows in results.items():
        for r in rows:
            lines.append(
                f"| {name} | {r['seed']} | {r['generations']} | {r['pair_turn_performance']:.3f} | "
                f"{r['best_pair_turn_performance']:.3f} | {r['pair_switches']:.1f} | {r['pair_mean_hold']:.1f} | "
                f"{r['noise_free_turn_performance']:.3f} | {r['noise_free_switches']:.0f} | "
                f"{r['noise_free_turn_share_a']:.2f} | {'yes' if r['turn_taking'] else 'no'} | "
                f"{r.get('skill_a', float('nan')):.2f} | {r.get('skill_b', float('nan')):.2f} | "
                f"{'yes' if r.get('predicts') else 'no'} |"
            )
    return "\n".join(lines)


def sample_best_pairs(run, every: int = 10, steps: int = 1000, batch: int = 250,
                      generations: int | None = None) -> dict:
    """The best pair of every `every`-th generation of a run (up to `generations`, default all), each in its
    noise-free game of `steps` steps: per sampled generation [n], whether it takes turns (`targets.takes_turns`),
    each agent's skill against persistence over the three inputs (`prediction.skill`) and per input [n, 3], and
    the share of each agent's error at the bearing's wrap (`prediction.wrap_error_share`)."""
    last = int(run.generations[-1]) + 1
    if generations is not None:
        if generations > last:
            raise ValueError(f"the run has {last} generations, fewer than the {generations} asked")
        last = generations
    gens = np.arange(0, last, every)
    a, b = select.best_pairs(run, gens.tolist())
    n = len(gens)
    out = dict(generation=gens, switches=np.empty(n), share=np.empty(n))
    for who in ("a", "b"):
        out.update({f"skill_{who}": np.empty(n), f"neuron_skill_{who}": np.empty((n, 3)),
                    f"wrap_share_{who}": np.empty(n), f"wrap_share_persistence_{who}": np.empty(n)})
    for start in range(0, n, batch):
        idx = np.arange(start, min(start + batch, n))
        pad = np.concatenate([idx, np.repeat(idx[-1:], batch - len(idx))])  # one compiled shape
        keys = jax.random.split(jax.random.PRNGKey(0), batch)
        trace = replay.play_pairs(a[pad], b[pad], keys, np.zeros(batch, np.float32), run.config, steps, record=True)
        stats = replay.pair_statistics(trace, run.config)
        k = len(idx)
        out["switches"][idx], out["share"][idx] = stats.switches[:k], stats.turn_share_a[:k]
        for who in ("a", "b"):
            predicted = np.asarray(getattr(trace, f"prediction_{who}"))[:k]
            inputs = np.asarray(getattr(trace, f"inputs_{who}"))[:k]
            s = prediction.skill(predicted, inputs)["persistence"]
            out[f"skill_{who}"][idx], out[f"neuron_skill_{who}"][idx] = s["all"], s["per_neuron"]
            wrap = prediction.wrap_error_share(predicted, inputs)
            out[f"wrap_share_{who}"][idx], out[f"wrap_share_persistence_{who}"][idx] = (
                wrap["agent"],
                wrap["persistence"],
            )
    out["takes_turns"] = targets.takes_turns(out["switches"], out["share"])
    out["both_predict"] = np.minimum(out["skill_a"], out["skill_b"]) > 0
    out["last"] = last
    return out


def score_windows(run, window: int = 500, every: int = 10, steps: int = 1000, batch: int = 250,
                  generations: int | None = None, samples: dict | None = None) -> list[dict]:
    """Turn-taking against prediction over a run (docs/calibration.md): for every `window` generations [w - window,
    w), the
    best pairs of every `every`-th generation (`sample_best_pairs`, or `samples` already made by it): the fraction
    that take turns noise-free, the fraction in which both agents beat persistence (skill > 0), and the fraction
    doing both; with the median skills. Windows end at window, 2 window, ... up to the run's last generation + 1,
    or up to `generations` (a run extended past its screening length scores as it was screened)."""
    s = samples if samples is not None else sample_best_pairs(run, every, steps, batch, generations)
    g, takes, predicts = s["generation"], s["takes_turns"], s["both_predict"]
    rows = []
    for end in range(window, s["last"] + 1, window):
        inside = (g >= end - window) & (g < end)
        if not inside.any():
            continue
        rows.append(dict(end=end, pairs=int(inside.sum()), turn_taking=float(takes[inside].mean()),
                         both_predict=float(predicts[inside].mean()),
                         both=float((takes & predicts)[inside].mean()),
                         median_skill_a=float(np.median(s["skill_a"][inside])),
                         median_skill_b=float(np.median(s["skill_b"][inside]))))
    return rows


def late_by_turn_taking(samples: dict, last_generations: int = 2000) -> dict:
    """The explanation the issue asks for, measured on one run's sampled best pairs of its last
    `last_generations` generations, split into those that take turns and those that do not: how many, their
    median skill per input neuron (y₁ bearing, y₂ distance, y₃ heading; agents A and B), and the median share of
    their error that falls at the bearing's wrap, the agents' and persistence's."""
    late = samples["generation"] >= samples["last"] - last_generations
    takes, out = samples["takes_turns"], {}
    for name, group in (("turn_taking", late & takes), ("not_turn_taking", late & ~takes)):
        row = dict(pairs=int(group.sum()))
        if group.any():
            for who in ("a", "b"):
                row[f"median_neuron_skill_{who}"] = np.median(samples[f"neuron_skill_{who}"][group], axis=0).tolist()
                for key in (f"wrap_share_{who}", f"wrap_share_persistence_{who}"):
                    row[f"median_{key}"] = float(np.median(samples[key][group]))
        out[name] = row
    return out


def meets_target(rows, last_generations: int = 2000, fraction: float = 0.5) -> bool:
    """The calibration's target for one run (both at the paper's length): over the windows of its last
    `last_generations` generations, at least
    `fraction` of the sampled best pairs both take turns and have both agents beat persistence."""
    end = rows[-1]["end"]
    late = [r for r in rows if r["end"] > end - last_generations]
    both = sum(r["both"] * r["pairs"] for r in late) / max(1, sum(r["pairs"] for r in late))
    return bool(both >= fraction)


def by_variant(runs: list[dict]) -> dict:
    """Each variant's runs together (the seeds are the unit): how many, how many meet the target (and the verdict
    word of the decision rule, tt_jax.study.decision, for a phenomenon that occurs on a seed or not), each seed's
    fractions over its last 2,000 generations (take turns / both beat persistence / both), and the medians over
    the seeds of the late pairs' per-neuron skills, turn-taking and not (`late_by_turn_taking`)."""
    out = {}
    for name in sorted({r["variant"] for r in runs}):
        mine = [r for r in runs if r["variant"] == name]
        row = dict(seeds=[r["seed"] for r in mine], runs=len(mine),
                   runs_meeting_target=sum(r["meets_target"] for r in mine))
        # "agents predict while they take turns" as a phenomenon that occurs on a seed or not, by the decision
        # rule of docs/preregistration.md (each variant a family of one): with 4 seeds always "too few seeds"
        occurs = {r["seed"]: float(r["meets_target"]) for r in mine}
        row["verdict"] = decision.decide([dict(name=name, family=name, null=0.5, band=None,
                                               **decision.summarise(occurs, 1, null=0.5, kind="occurs"))])[0]["verdict"]
        for key in ("turn_taking", "both_predict", "both"):
            row[f"last_2000_{key}"] = [float(np.mean([w[key] for w in r["windows"][-4:]])) for r in mine]
        for group in ("turn_taking", "not_turn_taking"):
            for who in ("a", "b"):
                skills = [r["late"][group][f"median_neuron_skill_{who}"] for r in mine if r["late"][group]["pairs"]]
                row[f"{group}_median_neuron_skill_{who}"] = np.median(skills, axis=0).tolist() if skills else None
                shares = [r["late"][group][f"median_wrap_share_persistence_{who}"] for r in mine
                          if r["late"][group]["pairs"]]
                row[f"{group}_median_wrap_share_persistence_{who}"] = float(np.median(shares)) if shares else None
        out[name] = row
    return out


def plot_front(result: dict, last_generations: int = 2000):
    """The trade-off front: per run, the fraction of the last `last_generations` generations' sampled best pairs
    that take turns against the fraction in which both agents beat persistence, one colour per variant."""
    from matplotlib import colormaps

    from tt_jax.study.common import figure

    fig, ax = figure(figsize=(6, 5))
    variants = sorted({r["variant"] for r in result["runs"]})
    colours = colormaps["tab10"](np.linspace(0, 1, 10))
    for i, name in enumerate(variants):
        xs, ys = [], []
        for r in (r for r in result["runs"] if r["variant"] == name):
            end = r["windows"][-1]["end"]
            late = [w for w in r["windows"] if w["end"] > end - last_generations]
            xs.append(np.mean([w["both_predict"] for w in late]))
            ys.append(np.mean([w["turn_taking"] for w in late]))
        ax.plot(xs, ys, "o", color=colours[i % 10], label=name, alpha=0.8)
    ax.plot([0.5, 1], [0.5, 0.5], "k:", lw=0.8)
    ax.plot([0.5, 0.5], [0.5, 1], "k:", lw=0.8)
    ax.set_xlabel("both agents beat persistence (fraction of sampled best pairs)")
    ax.set_ylabel("take turns noise-free (fraction)")
    ax.set_xlim(-0.02, 1.02), ax.set_ylim(-0.02, 1.02)
    ax.legend(fontsize=7)
    ax.set_title(f"turn-taking against prediction, last {last_generations} generations of each run", fontsize=9)
    return fig
