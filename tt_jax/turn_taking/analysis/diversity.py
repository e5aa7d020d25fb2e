"""Behavioural diversity of runs, to compare the population structures of paper section 4.1 (two populations,
one population, both agents on the same genome).

A best pair's behaviour is described by its noise-free game: role switches per 100 steps, mean holding time,
the coefficient of variation of the intervals between switches, log10 of the area covered and the turn share.
A run's diversity is the mean pairwise distance between the descriptors of its best pairs at generations spread
over the chosen span, with every descriptor scaled by its standard deviation over all the runs compared (so
the structures are measured on one common scale; a descriptor left undefined, the interval CV of a pair with
fewer than 3 switches, is left out of the distances of the pairs that lack it, never read as 0). Genotypic
diversity, the mean pairwise distance between the genomes of the elites (both populations') at the last chosen
generation, which must hold them, is reported beside it.
"""

from __future__ import annotations

import warnings

import numpy as np

from tt_jax.config import ConfigError
from tt_jax.run import select
from tt_jax.study import common
from tt_jax.turn_taking.analysis import lyapunov, trails

FEATURES = ("switch_rate", "mean_hold", "interval_cv", "log_area", "turn_share_a")


def descriptors(run, generations, steps: int) -> np.ndarray:
    """[G, features] for the best pairs of the run at `generations`."""
    a, b = select.best_pairs(run, generations)
    t = trails.trails(a, b, run.config, steps, 0.0)["noise_free"]
    rows = []
    for i in range(len(generations)):
        cv = lyapunov.interval_cv(t["switch_steps"][i])
        area = lyapunov.covered_area(np.stack([t["a"][i], t["b"][i]]), run.config.game.rear_scope_r)
        # the CV of a pair that switches fewer than 3 times is undefined (nan), not 0, which would be a perfectly
        # periodic exchange: mean_pairwise_distance leaves it out of the pairs that lack it
        rows.append([100 * t["switches"][i] / steps, t["mean_hold"][i], cv, np.log10(area), t["turn_share_a"][i]])
    return np.asarray(rows, float)


def mean_pairwise_distance(x: np.ndarray) -> float:
    """Mean Euclidean distance over all pairs of rows of x [N, F]. Fewer than 2 rows have no pair, and are
    refused (ValueError): the diversity of one genome is undefined, not 0. A nan entry (an undefined
    descriptor) is left out of the pairs of rows that lack it, their distance over the F' features both have
    scaled to all F by sqrt(F / F') (sklearn's nan_euclidean_distances)."""
    x = np.asarray(x, float)
    if len(x) < 2:
        raise ValueError(f"a mean pairwise distance needs at least 2 rows, got {len(x)}: the diversity of "
                         f"{len(x)} genome(s) or descriptor(s) is undefined")
    pairs = np.triu_indices(len(x), 1)
    diff = (x[:, None, :] - x[None, :, :])[pairs]  # [pairs, F]
    present = ~np.isnan(diff)
    shared = present.sum(-1)
    if (shared == 0).any():
        raise ValueError("two rows share no defined feature: their distance is undefined")
    squares = np.where(present, diff, 0.0) ** 2
    return float(np.sqrt(squares.sum(-1) * x.shape[1] / shared).mean())


def common_scale(described) -> np.ndarray:
    """Each descriptor's standard deviation over all rows of all runs (nan entries left out), the common scale
    of the structures compared; a descriptor that never varies (or is never defined) weighs nothing whatever
    its scale, so it is given 1."""
    with warnings.catch_warnings():  # a descriptor no row defines: nan, said by its scale of 1 and undefined_cv
        warnings.simplefilter("ignore", RuntimeWarning)
        scale = np.nanstd(np.concatenate(list(described)), 0)
    scale[~(scale > 0)] = 1.0
    return scale


def mean_descriptor(d: np.ndarray) -> dict:
    """Each descriptor's mean over the described pairs that define it (nan where none does)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return dict(zip(FEATURES, np.nanmean(d, 0)))


def undefined_cv(d: np.ndarray) -> int:
    """How many of a run's described best pairs have no interval CV (fewer than 3 role switches)."""
    return int(np.isnan(d[:, FEATURES.index("interval_cv")]).sum())


def compare(runs, generations: str, steps: int) -> dict:
    """Per run: structure, behavioural and genotypic diversity; and per structure their means."""
    chosen = [select.parse_generations(generations, run) for run in runs]
    for run, gens in zip(runs, chosen):
        if len(gens) < 2:
            raise ConfigError(f"--generations {generations}: {run.path} gives {len(gens)} generation; behavioural "
                              f"diversity over generations needs at least 2")
        select.elite_generations(gens[-1:], run)  # the genotypic diversity is of the last one's elites
    described = [(run, descriptors(run, gens, steps)) for run, gens in zip(runs, chosen)]
    scale = common_scale(d for _, d in described)
    per_run = []
    for (run, d), gens in zip(described, chosen):
        elites_a, elites_b = run.elites(gens[-1])
        genomes = elites_a if run.config.ga.structure == "one_population" else np.concatenate([elites_a, elites_b])
        per_run.append(dict(run=str(run.path), seed=run.seed, structure=run.config.ga.structure,
                            generations=int(len(run.generations)),
                            behavioural_diversity=mean_pairwise_distance(d / scale),
                            undefined_interval_cv=undefined_cv(d), genotypic_generation=int(gens[-1]),
                            genotypic_diversity=mean_pairwise_distance(genomes),
                            mean_descriptor=mean_descriptor(d)))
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
