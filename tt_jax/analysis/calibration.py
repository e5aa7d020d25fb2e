"""Calibration sweeps: short evolutions of config variants over a few seeds, each scored by the targets of
the turn-taking issue (turn performance, role switches, turn share), so that open parameters are chosen by
experiment. `scripts/calibrate.py` is its command line; `docs/calibration.md` reports the sweeps.

A sweep file is JSON: {"base": {section: {field: value}}, "variants": {name: {section: {field: value}}}}.
Every variant is the default config, then `base`, then its own changes. Runs go to OUT/<variant>/seed<N> and
are resumed when the sweep is started again, so an interrupted sweep loses at most one archive step per run.
"""

from __future__ import annotations

import json
from pathlib import Path

import jax
import numpy as np

from tt_jax.analysis import prediction, targets
from tt_jax.batch import replay
from tt_jax.config import Config, ConfigError
from tt_jax.run import archive
from tt_jax.run.evolve import evolve_many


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
    a, b = run.elites(generation)
    trace = replay.play_pairs(a[:1], b[:1], jax.random.split(jax.random.PRNGKey(0), 1), np.zeros(1, np.float32),
                              run.config, steps, record=True)
    out = {}
    for who in ("a", "b"):
        s = prediction.skill(np.asarray(getattr(trace, f"prediction_{who}")), np.asarray(getattr(trace, f"inputs_{who}")))
        out[f"skill_{who}"] = float(s["persistence"]["all"][0])
        out[f"skill_bearing_{who}"] = float(s["persistence"]["per_neuron"][0][0])
        out[f"prediction_mse_{who}"] = float(np.sum(s["agent_mse"][0]))
    out["predicts"] = bool(min(out["skill_a"], out["skill_b"]) > 0)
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
            lines.append(f"| {name} | {r['seed']} | {r['generations']} | {r['pair_turn_performance']:.3f} | "
                         f"{r['best_pair_turn_performance']:.3f} | {r['pair_switches']:.1f} | {r['pair_mean_hold']:.1f} | "
                         f"{r['noise_free_turn_performance']:.3f} | {r['noise_free_switches']:.0f} | "
                         f"{r['noise_free_turn_share_a']:.2f} | {'yes' if r['turn_taking'] else 'no'} | "
                         f"{r.get('skill_a', float('nan')):.2f} | {r.get('skill_b', float('nan')):.2f} | "
                         f"{'yes' if r.get('predicts') else 'no'} |")
    return "\n".join(lines)
