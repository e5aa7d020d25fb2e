"""One generation's games in one compiled call: all P x P pairings x the episode lengths, vmapped.

The three lengths (500, 1000, 1500) are independent games with their own noise, run as one masked scan of
max(T) steps so that pairings and lengths share a single vmap; each game's sums stop at its own T.
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp

from tt_jax import fitness, game
from tt_jax.config import Config


class Evaluation(NamedTuple):
    fitness_a: jax.Array  # F_a of eq. (7) for each agent of population A [P]
    fitness_b: jax.Array  # [P]
    games: fitness.GameSummary  # each field [P_a, P_b, lengths]

    @property
    def turn_performance(self):
        """Normalised turn performance of every pairing, averaged over the episode lengths [P_a, P_b]."""
        return jnp.mean(fitness.turn_performance(self.games), axis=-1)


def play_games(genomes_a, genomes_b, keys, lengths, config: Config) -> fitness.GameSummary:
    """Games between matching rows of genomes_a [N, D] and genomes_b [N, D], with lengths [N] and keys [N]."""
    steps = max(config.game.episode_lengths)

    def one(genome_a, genome_b, key, length):
        noise = game.sensor_noise(key, steps, config.game.sensor_noise)
        trace = game.rollout(genome_a, genome_b, noise, config)
        return fitness.summarize(
            trace.turn_a, trace.turn_b, trace.prediction_error_a, trace.prediction_error_b,
            length, config.game.min_turn_hold,
        )

    return jax.vmap(one)(genomes_a, genomes_b, keys, lengths)


def evaluate(pop_a, pop_b, key, config: Config) -> Evaluation:
    """Every agent of A against every agent of B, at every episode length; F_a = (1/P) sum_b mean_T score."""
    n_a, n_b = pop_a.shape[0], pop_b.shape[0]
    lengths = jnp.asarray(config.game.episode_lengths, jnp.int32)
    n_len = lengths.shape[0]
    ia, ib, il = (x.ravel() for x in jnp.meshgrid(jnp.arange(n_a), jnp.arange(n_b), jnp.arange(n_len), indexing="ij"))
    keys = jax.random.split(key, ia.shape[0])
    summary = play_games(pop_a[ia], pop_b[ib], keys, lengths[il], config)
    games = jax.tree.map(lambda x: x.reshape(n_a, n_b, n_len), summary)
    score = jnp.mean(fitness.game_score(games, config.fitness), axis=-1)  # [P_a, P_b], mean over lengths
    return Evaluation(fitness_a=jnp.mean(score, axis=1), fitness_b=jnp.mean(score, axis=0), games=games)


class Evaluator:
    """`evaluate` compiled once for a config; `traces` counts how often JAX had to trace it (should stay 1)."""

    def __init__(self, config: Config):
        self.config = config
        self.traces = 0
        self._compiled = jax.jit(self._traced)

    def _traced(self, pop_a, pop_b, key):
        self.traces += 1  # runs only while JAX traces, never on a cached call
        return evaluate(pop_a, pop_b, key, self.config)

    def __call__(self, pop_a, pop_b, key) -> Evaluation:
        return self._compiled(pop_a, pop_b, key)
