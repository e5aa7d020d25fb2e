"""Pairs x trials in one jit-compiled, vmapped call, in float64 inside a scoped `jax.enable_x64`.

Follows pce/simulation.py `Simulation.run_simulation` (a pair plays every trial, its performance is the
aggregate over trials). The toolkit computes in numpy float64 and its performances need float64 to be
reproduced (float32 moves them by up to 2e-4), so `evaluate_pairs` turns x64 on for its own computation only:
`jax.enable_x64` is a thread-local context manager that is part of jit's cache key, so nothing compiled or
created outside it (the turn-taking model's float32 arrays) changes.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.config import ConfigError
from tt_jax.pce.config import PCEParams
from tt_jax.pce.model import dynamics, performance, trials


class Evaluation(NamedTuple):
    performance: np.ndarray  # [pairs]: aggregated over trials
    trials: np.ndarray  # [pairs, trials]


def play_pairs(genotypes_a, genotypes_b, start: trials.Starts, params: PCEParams, batch_size: int = 64):
    """(performance [pairs], per-trial performance [pairs, trials]) of pairs of genotypes [pairs, G]: agent 0
    of pair k carries genotypes_a[k], agent 1 genotypes_b[k]; every pair plays the same trials. Traceable; the
    pairs go `batch_size` at a time (lax.map), so that memory, which holds each trial's positions, stays
    bounded (64 pairs of 30 trials of 2,000 steps: 61 MB in float64)."""
    agents, objects, reverse = (jnp.asarray(x, genotypes_a.dtype if x.dtype != bool else bool) for x in start)

    def pair(genotypes):
        ph = jax.vmap(dynamics.phenotype, in_axes=(0, None))(genotypes, params.agent)
        play = jax.vmap(dynamics.trial, in_axes=(None, 0, 0, 0, None))
        per_trial = performance.trial_performance(play(ph, agents, objects, reverse, params), params)
        return performance.aggregate(per_trial, params), per_trial

    return jax.lax.map(pair, jnp.stack([genotypes_a, genotypes_b], axis=1), batch_size=batch_size)


@functools.partial(jax.jit, static_argnames="params")
def _evaluate(genotypes_a, genotypes_b, params: PCEParams):
    return play_pairs(genotypes_a, genotypes_b, trials.starts(params), params)


def evaluate_pairs(params: PCEParams, genotypes_a, genotypes_b, dtype=np.float64) -> Evaluation:
    """Agent 0 of pair k carries genotypes_a[k], agent 1 genotypes_b[k] ([pairs, G] each); every pair plays the
    same trials (trials.starts). dtype float32 is there to measure what float64 buys."""
    dtype = np.dtype(dtype)
    if dtype not in (np.float32, np.float64):
        raise ConfigError(f"dtype must be float32 or float64, got {dtype}")
    size = dynamics.genotype_size(params.agent.num_neurons)
    ga, gb = np.asarray(genotypes_a, np.float64), np.asarray(genotypes_b, np.float64)
    if ga.ndim != 2 or ga.shape != gb.shape or ga.shape[1] != size:
        raise ConfigError(f"genotypes must be two [pairs, {size}] arrays for {params.agent.num_neurons} neurons, "
                          f"got {list(ga.shape)} and {list(gb.shape)}")
    with jax.enable_x64(dtype == np.float64):
        out = _evaluate(jnp.asarray(ga, dtype), jnp.asarray(gb, dtype), params)
        return Evaluation(*(np.asarray(x) for x in out))
