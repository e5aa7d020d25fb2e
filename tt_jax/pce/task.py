"""Perceptual crossing as a task of the engine (tt_jax.tasks): evolution with the engine's GA, run loop,
archive, resume and export.

A generation plays the pairs its structure needs, every pair the same trials (the toolkit's fixed start
positions, `trials.starts`: a pair's performance does not depend on the generation's key), in float64
(`x64`), with the performance of `tt_jax.pce.batch.evaluate.play_pairs`, the function that replays the toolkit's
published runs, so an archived fitness is what a replay of its pair gives.
- "same_genome" (the default, the toolkit's aligned populations): pair (A_i, B_i) only; games [S, P];
- "two_populations": every (A_i, B_j); games [S, P, P]; an agent's fitness is its mean over partners
  (the turn-taking model's eq. 7 form), the pairs' performances their aggregate over trials.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.pce.batch.evaluate import play_pairs
from tt_jax.pce.config import PCEConfig
from tt_jax.pce.model import dynamics, trials
from tt_jax.protocol import Evaluation  # the record every task's score returns


class Games(NamedTuple):
    performance: jax.Array  # [S, P] (same_genome) or [S, P_a, P_b]: each pair's aggregate over trials
    trial_performance: jax.Array  # [..., trials]


class PerceptualCrossing:
    name = "perceptual_crossing"
    config_class = PCEConfig
    x64 = True  # the toolkit's performances need float64 (float32 moves them by up to 2.3e-4)

    def genome_size(self, config: PCEConfig) -> int:
        return dynamics.genotype_size(config.pce.agent.num_neurons)

    def random_genomes(self, key, n: int, config: PCEConfig):
        """pyevolver's get_random_genotype: every gene uniform on the gene range."""
        low, high = config.pce.agent.gene_range
        with jax.enable_x64(True):  # float64 wherever it is called from
            return np.asarray(jax.random.uniform(key, (n, self.genome_size(config)), jnp.float64, low, high))

    def gene_bounds(self, config: PCEConfig):
        return tuple(config.pce.agent.gene_range)  # pyevolver clips every mutated gene to its search range

    def play_generation(self, pops_a, pops_b, keys, config: PCEConfig, mesh=None):
        # keys unused: the trials are the toolkit's fixed ones. mesh unused: one device (see docs/pce.md).
        S, P, D = pops_a.shape
        if config.ga.structure == "same_genome":
            a, b, shape = pops_a.reshape(S * P, D), pops_b.reshape(S * P, D), (S, P)
        else:
            a = jnp.repeat(pops_a, P, axis=1).reshape(S * P * P, D)  # pair (i, j) at i * P + j
            b = jnp.tile(pops_b, (1, P, 1)).reshape(S * P * P, D)
            shape = (S, P, P)
        perf, per_trial = play_pairs(a, b, trials.starts(config.pce), config.pce)
        return Games(perf.reshape(shape), per_trial.reshape(*shape, -1))

    def score(self, games: Games, config: PCEConfig):
        games = Games(*(np.asarray(x) for x in games))
        perf = games.performance
        if config.ga.structure == "same_genome":
            return Evaluation(fitness_a=perf, fitness_b=perf, games=games)
        return Evaluation(fitness_a=perf.mean(axis=-1), fitness_b=perf.mean(axis=-2), games=games)

    def aligned_scores(self, games: Games, config: PCEConfig) -> np.ndarray:
        perf = np.asarray(games.performance)
        return perf if config.ga.structure == "same_genome" else np.diagonal(perf, axis1=-2, axis2=-1)

    def scored_by(self, generation: int, config: PCEConfig) -> PCEConfig:
        return config  # no fitness schedule

    def metrics(self, games: Games, ia: int, ib: int) -> dict[str, float]:
        perf, per_trial = np.asarray(games.performance), np.asarray(games.trial_performance)
        at = (ia,) if perf.ndim == 1 else (ia, ib)
        return dict(pair_performance=perf[at], pair_mean_trial=per_trial[at].mean(),
                    pair_best_trial=per_trial[at].max())
