"""Behavioural diversity of runs, to compare the population structures of paper section 4.1 (two populations,
one population, both agents on the same genome).

A best pair's behaviour is described by its noise-free game: role switches per 100 steps, mean holding time,
the coefficient of variation of the intervals between switches, log10 of the area covered and the turn share.
A run's diversity is the mean pairwise distance between the descriptors of its best pairs at generations spread
over the chosen span, with every descriptor scaled by its standard deviation over all the runs compared (so
the structures are measured on one common scale). Genotypic diversity, the mean pairwise distance between the
genomes of the elites (both populations') at the last chosen generation, is reported beside it.
"""

from __future__ import annotations

import numpy as np

from tt_jax.analysis import common, lyapunov, trails

FEATURES = ("switch_rate", "mean_hold", "interval_cv", "log_area", "turn_share_a")


def descriptors(run, generations, steps: int) -> np.ndarray:
    """[G, features] for the best pairs of the run at `generations`."""
    a, b = common.best_pairs(run, generations)
    t = trails.trails(a, b, run.config, steps, 0.0)["noise_free"]
    rows = []
    for i in range(len(generations)):
        cv = lyapunov.interval_cv(t["switch_steps"][i])
        area = lyapunov.covered_area(np.stack([t["a"][i], t["b"][i]]), run.config.game.rear_scope_r)
        rows.append([100 * t["switches"][i] / steps, t["mean_hold"][i], 0.0 if np.isnan(cv) else cv,
                     np.log10(area), t["turn_share_a"][i]])
    return np.asarray(rows, float)


def mean_pairwise_distance(x: np.ndarray) -> float:
    if len(x) < 2:
        return 0.0
    d = np.sqrt(((x[:, None, :] - x[None, :, :]) ** 2).sum(-1))
    return float(d[np.triu_indices(len(x), 1)].mean())


def compare(runs, generations: str, steps: int) -> dict:
    """Per run: structure, behavioural and genotypic diversity; and per structure their means."""
    chosen = [common.parse_generations(generations, run) for run in runs]
    described = [(run, descriptors(run, gens, steps)) for run, gens in zip(runs, chosen)]
    scale = np.concatenate([d for _, d in described]).std(0)
    scale[scale == 0] = 1.0
    per_run = []
    for (run, d), gens in zip(described, chosen):
        elites_a, elites_b = run.elites(gens[-1])
        genomes = elites_a if run.config.ga.structure == "one_population" else np.concatenate([elites_a, elites_b])
        per_run.append(dict(run=str(run.path), seed=run.seed, structure=run.config.ga.structure,
                            generations=int(len(run.generations)),
                            behavioural_diversity=mean_pairwise_distance(d / scale),
                            genotypic_diversity=mean_pairwise_distance(genomes),
                            mean_descriptor=dict(zip(FEATURES, d.mean(0)))))
    by_structure = {}
    for r in per_run:
        by_structure.setdefault(r["structure"], []).append(r["behavioural_diversity"])
    return dict(features=FEATURES, scale=dict(zip(FEATURES, scale)), runs=per_run,
                by_structure={k: dict(mean=float(np.mean(v)), runs=len(v), values=v) for k, v in by_structure.items()})


def plot(result: dict):
    fig, ax = common.figure(figsize=(6, 4))
    names = list(result["by_structure"])
    for i, name in enumerate(names):
        values = result["by_structure"][name]["values"]
        ax.plot(np.full(len(values), i), values, "o", alpha=0.7)
        ax.plot([i - 0.2, i + 0.2], [np.mean(values)] * 2, "k-")
    ax.set_xticks(range(len(names)), [n.replace("_", " ") for n in names])
    ax.set_ylabel("behavioural diversity (mean pairwise distance)")
    ax.set_title("diversity of the best pairs' behaviour over generations", fontsize=9)
    return fig
