"""Population structures (paper section 4.1; issue 19 item 7): two populations (the paper's), one population
(self-play) and one genome carrying both networks, compared on like quantities with the run as the unit.

Per run, at every sampled generation g (default every 100th, where the exports keep all elites):
- genotypic diversity *within* a population: the mean pairwise Euclidean distance between the E elites of one
  population, for A and for B separately (one population: A is B, one number); for two populations and the
  same genome, the distance *between* populations (mean distance of A's elites to B's) is its own number;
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

from tt_jax.analysis import common, diversity, targets, verdicts
from tt_jax.batch import replay


def within(genomes: np.ndarray) -> float:
    """Mean pairwise distance between the rows of genomes [E, D]."""
    return diversity.mean_pairwise_distance(np.asarray(genomes, float))


def between(a: np.ndarray, b: np.ndarray) -> float:
    """Mean distance between every row of a [E, D] and every row of b."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.linalg.norm(a[:, None, :] - b[None, :, :], axis=-1).mean())


def genotypic(run, generations) -> dict:
    """Per sampled generation: within A, within B (None for one population: B is A), between A and B."""
    one = run.config.ga.structure == "one_population"
    rows = []
    for g in generations:
        a, b = run.elites(g)
        rows.append(dict(generation=int(g), within_a=within(a), within_b=None if one else within(b),
                         between=None if one else between(a, b)))
    return dict(per_generation=rows, within=float(np.mean([np.mean([x for x in (r["within_a"], r["within_b"])
                                                                      if x is not None]) for r in rows])),
                within_a=float(np.mean([r["within_a"] for r in rows])),
                within_b=None if one else float(np.mean([r["within_b"] for r in rows])),
                between=None if one else float(np.mean([r["between"] for r in rows])))


def self_turn_taking(runs, generations, steps: int) -> dict:
    """{seed: dict(relatives=fraction, others=fraction, games=...)} for runs of one structure (see the module
    docstring): every elite of A of run r at generation g against every elite of B of every run at g."""
    config = runs[0].config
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


def compare(runs, generations: str, self_generations: str, steps: int) -> dict:
    """Every run's numbers, grouped by structure, and the run-level tests of the paper's claims."""
    by_structure: dict[str, list] = {}
    for run in runs:
        by_structure.setdefault(run.config.ga.structure, []).append(run)
    chosen = {id(run): common.parse_generations(generations, run) for run in runs}
    described = {id(run): diversity.descriptors(run, chosen[id(run)], steps) for run in runs}
    scale = np.concatenate(list(described.values())).std(0)
    scale[scale == 0] = 1.0
    result = dict(features=list(diversity.FEATURES), scale=dict(zip(diversity.FEATURES, scale.tolist())),
                  structures={})
    for structure, group in by_structure.items():
        self_gens = common.parse_generations(self_generations, group[0])
        selfplay = self_turn_taking(group, self_gens, steps)
        rows = []
        for run in group:
            d = described[id(run)]
            h = run.history()
            last = slice(-2000, None)
            rows.append(dict(run=str(run.path), seed=run.seed, generations=int(run.generations[-1]) + 1,
                             genotypic=genotypic(run, chosen[id(run)]),
                             behavioural_diversity=diversity.mean_pairwise_distance(d / scale),
                             switch_rate=float(d[:, 0].mean()), mean_descriptor=dict(zip(diversity.FEATURES, d.mean(0))),
                             noisy_switches_last_2000=float(np.mean(h["pair_switches"][last])),
                             noisy_turn_performance_last_2000=float(np.mean(h["pair_turn_performance"][last])),
                             self_turn_taking=selfplay[run.seed]))
        result["structures"][structure] = dict(runs=rows, self_generations=self_gens)
    result["tests"] = tests(result["structures"])
    return result


def tests(structures: dict) -> dict:
    """The paper's claims with the run as the unit: less genotypic (within a population) and behavioural
    diversity with one population and with the same genome than with two populations; one population's agents
    take turns with their own lineage's relatives better than with other lineages' agents (per seed, k of n
    and the sign test)."""
    out = {}
    two = structures.get("two_populations", {}).get("runs", [])
    for other in ("one_population", "same_genome"):
        runs = structures.get(other, {}).get("runs", [])
        if not runs or not two:
            continue
        for name, value in (("genotypic", lambda r: r["genotypic"]["within"]),
                            ("behavioural", lambda r: r["behavioural_diversity"])):
            test = verdicts.run_level_mann_whitney([value(r) for r in runs], [value(r) for r in two])
            # the verdict rule with runs as seeds: k of the structure's runs below the two populations' median
            word = verdicts.verdict(test["k"], test["n_lower"], test["n_lower"], test["p"])
            out[f"{other}_less_{name}_diversity"] = dict(**test, verdict=word)
    for structure, group in structures.items():
        effects = {r["seed"]: r["self_turn_taking"]["relatives"] - r["self_turn_taking"]["others"] for r in group["runs"]}
        test = verdicts.across_seeds(effects, 1)
        word = verdicts.verdict(test["k"], test["n"], test["seeds"], test["sign_test_p"])
        out[f"{structure}_relatives_better"] = dict(effects=effects, **test, verdict=word)
    return out


def markdown(result: dict) -> str:
    """The page's two tables: each structure's medians over its runs, and the claims with their verdicts."""
    lines = ["| structure | runs | generations | genotypic diversity within (median) | between A and B | "
             "behavioural diversity | switches / 100 steps | takes turns: relatives | others |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, group in result["structures"].items():
        runs = group["runs"]

        def med(value):
            values = [value(r) for r in runs]
            values = [v for v in values if v is not None and not np.isnan(v)]
            return f"{np.median(values):.3g}" if values else "–"

        gens = sorted({r["generations"] for r in runs})
        lines.append(f"| {name.replace('_', ' ')} | {len(runs)} | {', '.join(map(str, gens))} | "
                     f"{med(lambda r: r['genotypic']['within'])} | {med(lambda r: r['genotypic']['between'])} | "
                     f"{med(lambda r: r['behavioural_diversity'])} | {med(lambda r: r['switch_rate'])} | "
                     f"{med(lambda r: r['self_turn_taking']['relatives'])} | {med(lambda r: r['self_turn_taking']['others'])} |")
    lines += ["", "| claim (paper §4.1) | runs in the paper's direction | test | p | verdict |", "|---|---|---|---|---|"]
    for key, test in result["tests"].items():
        if "relatives" in key:
            lines.append(f"| {key.replace('_', ' ')} | {test['k']} of {test['n']} | sign test across seeds | "
                         f"{test['sign_test_p']:.3g} | {test['verdict']} |")
        else:
            lines.append(f"| {key.replace('_', ' ')} than two populations | {test['k']} of {test['n_lower']} below the "
                         f"two populations' median | Mann-Whitney, runs as the unit ({test['n_lower']} vs "
                         f"{test['n_higher']}) | {test['p']:.3g} | {test['verdict']} |")
    return "\n".join(lines) + "\n"


def plot(result: dict):
    fig, axes = common.figure(1, 3, figsize=(13, 4))
    names = list(result["structures"])
    for ax, (key, label) in zip(axes, (("within", "genotypic diversity within a population"),
                                       ("behavioural", "behavioural diversity"), ("switch_rate", "switches / 100 steps"))):
        for i, name in enumerate(names):
            runs = result["structures"][name]["runs"]
            values = [r["genotypic"]["within"] if key == "within" else
                      r["behavioural_diversity"] if key == "behavioural" else r["switch_rate"] for r in runs]
            ax.plot(np.full(len(values), i), values, "o", alpha=0.7)
            ax.plot([i - 0.2, i + 0.2], [np.median(values)] * 2, "k-")
        ax.set_xticks(range(len(names)), [n.replace("_", " ") for n in names], fontsize=8)
        ax.set_title(label, fontsize=9)
    return fig
