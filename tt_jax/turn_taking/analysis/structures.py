"""Population structures (paper section 4.1): two populations (the paper's), one population
(self-play) and one genome carrying both networks, compared on like quantities with the run as the unit.

Per run, at every sampled generation g (default every 100th, where the exports keep all elites; a generation
whose elites are not kept is refused, never measured on the best pair alone):
- genotypic diversity *within* a population: the mean pairwise Euclidean distance between the E elites of one
  population, for A and for B separately (one population: A is B, one number); for two populations and the
  same genome, the distance *between* populations (mean distance of A's elites to B's) is its own number. The
  run's numbers are the means over its sampled generations after 0; generation 0, the random initial
  populations (not evolved diversity), is reported apart. The robustness reading beside it: the median of the
  within-population diversity over the sampled generations >= 1,000;
- behavioural diversity: the mean pairwise distance, over the sampled generations, of the best pair's
  descriptors (`diversity.descriptors`: switch rate, mean holding time, CV of switch intervals, log area, turn
  share), scaled by each descriptor's standard deviation over all runs compared; the mean switch rate beside it;
- self-turn-taking: at generations spread over the run, each elite of A against each elite of B of the same run
  and generation (its lineage's relatives; for one population these include the agent itself) against the
  elites of B of the other runs of the same structure at the same generation (other lineages): the fraction of
  games that take turns (`targets.takes_turns`, noise-free).
The run-level comparisons use scipy's Mann-Whitney U with the runs as the unit (8 against 8).
"""

from __future__ import annotations

import numpy as np

from tt_jax.config import ConfigError
from tt_jax.run.archive import ArchiveError
from tt_jax.run import select
from tt_jax.study import common, decision
from tt_jax.turn_taking.analysis import diversity, targets
from tt_jax.turn_taking.batch import replay

RANDOM_START = 0  # generation 0: random genomes, reported apart from the evolved diversity
LATE = 1000  # the robustness reading: the median over the sampled generations from here on
NOISY_LAST = 2000  # the evolution's own (noisy) games of the best pair over a run's last generations


def within(genomes: np.ndarray) -> float:
    """Mean pairwise distance between the rows of genomes [E, D]."""
    return diversity.mean_pairwise_distance(np.asarray(genomes, float))


def between(a: np.ndarray, b: np.ndarray) -> float:
    """Mean distance between every row of a [E, D] and every row of b."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1).mean())


def genotypic_row(run, generation: int, one: bool) -> dict:
    """One generation's elites: within A, within B and between (None for one population: B is A), and
    `within`, the mean of the within-population numbers. Fewer than 2 elites are refused."""
    a, b = run.elites(generation)
    if len(a) < 2:
        raise ArchiveError(f"{run.path} keeps {len(a)} elite per population (ga.elites): a within-population "
                           f"diversity needs at least 2")
    row = dict(generation=int(generation), elites=len(a), within_a=within(a), within_b=None if one else within(b),
               between=None if one else between(a, b))
    row["within"] = row["within_a"] if one else (row["within_a"] + row["within_b"]) / 2
    return row


def genotypic(run, generations) -> dict:
    """The run's genotypic diversity (see the module docstring): its rows, one per sampled generation after 0
    (each must hold the elites), their means, the median of `within` over the rows >= LATE (None where there is
    none, `late_generations` saying so), and generation 0 apart (None where it is not sampled)."""
    one = run.config.ga.structure == "one_population"
    rows = [genotypic_row(run, g, one) for g in select.elite_generations(generations, run)]
    start = next((r for r in rows if r["generation"] == RANDOM_START), None)
    rows = [r for r in rows if r["generation"] != RANDOM_START]
    if not rows:
        raise ArchiveError(f"--generations: {run.path} gives no generation after {RANDOM_START}; its genotypic "
                           f"diversity is measured on evolved populations")
    mean = lambda key: None if one and key in ("within_b", "between") else float(np.mean([r[key] for r in rows]))
    late = [r["within"] for r in rows if r["generation"] >= LATE]
    return dict(per_generation=rows, generation_0=start, within=mean("within"), within_a=mean("within_a"),
                within_b=mean("within_b"), between=mean("between"),
                within_median_late=float(np.median(late)) if late else None, late_from=LATE,
                late_generations=len(late))


def self_turn_taking(runs, generations, steps: int) -> dict:
    """{seed: dict(relatives=fraction, others=fraction, games=...)} for runs of one structure (see the module
    docstring): every elite of A of run r at generation g against every elite of B of every run at g."""
    config = runs[0].config
    for run in runs:
        select.elite_generations(generations, run)
    elites = {g: [run.elites(g) for run in runs] for g in generations}
    ga, gb, own = [], [], []
    for g in generations:
        for i in range(len(runs)):
            a = elites[g][i][0]
            for j in range(len(runs)):
                b = elites[g][j][1]
                for x in a:
                    for y in b:
                        ga.append(x), gb.append(y), own.append((i, i == j))
    ga, gb = np.asarray(ga, np.float32), np.asarray(gb, np.float32)
    switches, share = _play(ga, gb, config, steps)
    tt = targets.takes_turns(switches, share)
    out = {}
    for i, run in enumerate(runs):
        rel = [t for t, (k, same) in zip(tt, own) if k == i and same]
        oth = [t for t, (k, same) in zip(tt, own) if k == i and not same]
        out[run.seed] = dict(relatives=float(np.mean(rel)), others=float(np.mean(oth)) if oth else float("nan"),
                             relatives_games=len(rel), others_games=len(oth))
    return out


def _play(a, b, config, steps: int, batch: int = 4096):
    """(switches, A's turn share) of the noise-free games of the rows of a and b, in batches of one compiled
    shape."""
    import jax

    n = len(a)
    size = min(batch, n)
    parts = []
    for start in range(0, n, size):
        rows = np.arange(start, start + size) % n
        trace = replay.play_pairs(a[rows], b[rows], jax.random.split(jax.random.PRNGKey(0), size),
                                  np.zeros(size, np.float32), config, steps, record=False)
        s = replay.pair_statistics(trace, config)
        keep = min(size, n - start)
        parts.append((s.switches[:keep], s.turn_share_a[:keep]))
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(2))


def compare(runs, generations: str, self_generations: str, steps: int, progress=None) -> dict:
    """Every run's numbers, grouped by structure, and the run-level tests of the paper's claims. `progress`
    (iterable, total, desc) wraps the loops over runs and structures (e.g. tt_jax.cli.args.progress)."""
    progress = progress or (lambda iterable, total, desc: iterable)
    by_structure: dict[str, list] = {}
    for run in runs:
        by_structure.setdefault(run.config.ga.structure, []).append(run)
    chosen = {id(run): select.elite_generations(select.parse_generations(generations, run), run) for run in runs}
    for run in runs:  # refused before any game is played
        if len(chosen[id(run)]) < 2:
            raise ConfigError(f"--generations {generations}: {run.path} gives {len(chosen[id(run)])} generation; "
                              f"the diversities over generations need at least 2")
    described = {id(run): diversity.descriptors(run, chosen[id(run)], steps)
                 for run in progress(runs, len(runs), "runs' descriptors")}
    scale = diversity.common_scale(described.values())
    result = dict(features=list(diversity.FEATURES), scale=dict(zip(diversity.FEATURES, scale.tolist())),
                  structures={})
    for structure, group in progress(list(by_structure.items()), len(by_structure), "structures' relatives"):
        self_gens = select.parse_generations(self_generations, group[0])
        selfplay = self_turn_taking(group, self_gens, steps)
        rows = []
        for run in group:
            d = described[id(run)]
            h = run.history()
            last = min(NOISY_LAST, len(h["generation"]))  # all of a shorter run, and it says how many
            rows.append(dict(run=str(run.path), seed=run.seed, generations=int(run.generations[-1]) + 1,
                             genotypic=genotypic(run, chosen[id(run)]),
                             behavioural_diversity=diversity.mean_pairwise_distance(d / scale),
                             undefined_interval_cv=diversity.undefined_cv(d),
                             switch_rate=float(d[:, 0].mean()),
                             mean_descriptor=diversity.mean_descriptor(d),
                             noisy_last=dict(generations=last,
                                             switches=float(np.mean(h["pair_switches"][-last:])),
                                             turn_performance=float(np.mean(h["pair_turn_performance"][-last:]))),
                             self_turn_taking=selfplay[run.seed]))
        result["structures"][structure] = dict(runs=rows, self_generations=self_gens)
    result["tests"] = tests(result["structures"])
    return result


BAND = 0.05  # a negligible difference: 5 % of the two populations' median diversity, or 0.05 of a fraction


def tests(structures: dict) -> dict:
    """The paper's claims with the run as the unit, by the decision rule of docs/preregistration.md
    (tt_jax.study.decision): less genotypic (within a population) and behavioural diversity with one
    population and with the same genome than with two populations (runs of two structures are not paired: the
    difference of medians with a bootstrap within groups, the two-sided exact Mann-Whitney test, Holm over the
    four rows, the negligible band 5 % of the two populations' median); each structure's agents taking turns
    with their own lineage's relatives better than with other lineages' (per run relatives - others, the sign
    test across runs, Holm over the three structures). The genotypic rows' robustness readings (each run's
    median over generations >= LATE) are a family of their own, tested where every run has such generations."""
    rows = []
    two = structures.get("two_populations", {}).get("runs", [])
    readings = (("genotypic", lambda r: r["genotypic"]["within"], False),
                ("behavioural", lambda r: r["behavioural_diversity"], False),
                ("genotypic", lambda r: r["genotypic"]["within_median_late"], True))
    for other in ("one_population", "same_genome"):
        runs = structures.get(other, {}).get("runs", [])
        if not runs or not two:
            continue
        for name, value, robustness in readings:
            values, reference = [value(r) for r in runs], [value(r) for r in two]
            if None in values + reference:  # a run without generations >= LATE: no robustness reading
                continue
            key = f"{other}_less_{name}_diversity" + (f"_from_{LATE}" if robustness else "")
            rows.append(dict(name=key, family="diversity, robustness" if robustness else "diversity", null=0.0,
                             band=BAND * float(np.median(reference)), robustness=robustness,
                             runs=len(values), reference_runs=len(reference),
                             **decision.summarise_two_groups(values, reference, direction=-1)))
    for structure, group in structures.items():
        # a run with no other lineage (nan, None once read back from the JSON) has no effect: undefined
        pair = lambda st: (st["relatives"], st["others"])
        effects = {
            r["seed"]: (
                None
                if None in pair(r["self_turn_taking"])
                else r["self_turn_taking"]["relatives"] - r["self_turn_taking"]["others"]
            )
            for r in group["runs"]
        }
        rows.append(dict(name=f"{structure}_relatives_better", family="relatives", null=0.0, band=BAND,
                         effects=effects, **decision.summarise(effects, 1, null=0.0)))
    return {r["name"]: r for r in decision.decide(rows)}


def median_text(values) -> str:
    """The median of the runs' values for the page; a run without the value is counted, never dropped
    silently ('–' where no run has it)."""
    known = [v for v in values if v is not None and not np.isnan(v)]
    if not known:
        return "–"
    text = f"{np.median(known):.3g}"
    return text if len(known) == len(values) else f"{text} ({len(known)} of {len(values)} runs)"


def markdown(result: dict) -> str:
    """The page's two tables: each structure's medians over its runs, and the claims with their verdicts."""
    lines = ["| structure | runs | generations | genotypic diversity within (median; generations > 0) | "
             f"within, median over generations ≥ {LATE:,} | within at generation 0 (random) | between A and B | "
             "behavioural diversity | switches / 100 steps | takes turns: relatives | others |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, group in result["structures"].items():
        runs = group["runs"]
        med = lambda value: median_text([value(r) for r in runs])
        start = lambda r: r["genotypic"]["generation_0"]["within"] if r["genotypic"]["generation_0"] else None
        gens = sorted({r["generations"] for r in runs})
        lines.append(
            f"| {name.replace('_', ' ')} | {len(runs)} | {', '.join(map(str, gens))} | "
            f"{med(lambda r: r['genotypic']['within'])} | {med(lambda r: r['genotypic']['within_median_late'])} | "
            f"{med(start)} | {med(lambda r: r['genotypic']['between'])} | "
            f"{med(lambda r: r['behavioural_diversity'])} | {med(lambda r: r['switch_rate'])} | "
            f"{med(lambda r: r['self_turn_taking']['relatives'])} | {med(lambda r: r['self_turn_taking']['others'])} |"
        )
    lines += ["", "| claim (paper §4.1) | effect [95 % interval] | runs | test | p (Holm, family) | verdict |",
              "|---|---|---|---|---|---|"]
    for key, test in result["tests"].items():
        effect = f"{test['summary']:.3g} [{test['interval'][0]:.3g}, {test['interval'][1]:.3g}]"
        p = f"{test['p_corrected']:.3g} ({test['family']}, m = {test['m']})"
        if "relatives" in key:
            lines.append(f"| {key.replace('_', ' ')} | median relatives - others {effect} | {test['k']} of {test['n']} "
                         f"above 0 ({test['ties']} ties) | sign test across runs | {p} | {test['verdict']} |")
        else:
            claim = key.removesuffix(f"_from_{LATE}").replace("_", " ") + " than two populations"
            if test.get("robustness"):
                claim += f" (robustness: each run's median over generations ≥ {LATE:,})"
            lines.append(f"| {claim} | difference of medians {effect} | {test['runs']} vs {test['reference_runs']} | "
                         f"two-sided exact Mann-Whitney, runs as the unit | {p} | {test['verdict']} |")
    return "\n".join(lines) + "\n"


def plot(result: dict):
    fig, axes = common.figure(1, 3, figsize=(13, 4))
    names = list(result["structures"])
    for ax, (key, label) in zip(
        axes,
        (
            ("within", "genotypic diversity within a population (gens > 0)"),
            ("behavioural", "behavioural diversity"),
            ("switch_rate", "switches / 100 steps"),
        ),
    ):
        for i, name in enumerate(names):
            runs = result["structures"][name]["runs"]
            values = [r["genotypic"]["within"] if key == "within" else
                      r["behavioural_diversity"] if key == "behavioural" else r["switch_rate"] for r in runs]
            ax.plot(np.full(len(values), i), values, "o", alpha=0.7)
            ax.plot([i - 0.2, i + 0.2], [np.median(values)] * 2, "k-")
        ax.set_xticks(range(len(names)), [n.replace("_", " ") for n in names], fontsize=8)
        ax.set_title(label, fontsize=9)
    return fig
