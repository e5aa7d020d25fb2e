"""One generation's games in one compiled call: all P x P pairings x the episode lengths, vmapped.

The games of the three lengths (500, 1000, 1500) are independent, each with its own noise. They run as one
batch in stages, so that no step is computed past a game's end: all games play steps 0-499, the games of
T >= 1000 go on to step 999, and those of T = 1500 to step 1499. That is exactly sum(T) steps per pairing,
where one masked scan of max(T) steps would cost len(T) x max(T) (4,500 against 3,000).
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
    games: fitness.GameSummary  # each field [P_a, P_b, lengths], lengths in config order

    @property
    def turn_performance(self):
        """Normalised turn performance of every pairing, averaged over the episode lengths [P_a, P_b]."""
        return jnp.mean(fitness.turn_performance(self.games), axis=-1)


def play_games(genomes_a, genomes_b, key, config: Config) -> fitness.GameSummary:
    """Every row pair of genomes_a [N, D] and genomes_b [N, D], at every episode length, with sensor noise.

    Returns summaries whose fields are [lengths, N], lengths in config order."""
    lengths = config.game.episode_lengths
    n, n_len = genomes_a.shape[0], len(lengths)
    order = sorted(range(n_len), key=lambda i: -lengths[i])  # longest first: the games still running are a prefix
    T = [lengths[i] for i in order]
    keys = jax.random.split(key, n_len * n).reshape(n_len, n, -1)[jnp.array(order)].reshape(n_len * n, -1)
    noise = jax.vmap(lambda k: game.sensor_noise(k, T[0], config.game.sensor_noise))(keys)
    ga, gb = jnp.tile(genomes_a, (n_len, 1)), jnp.tile(genomes_b, (n_len, 1))
    state = jax.tree.map(lambda x: jnp.broadcast_to(x, (n_len * n, *jnp.shape(x))), game.initial_game_state(config))
    play = jax.vmap(lambda a, b, s, z: game.run(a, b, s, z, config))

    ends = sorted(set(T))
    segments, start = [], 0
    for end in ends:
        active = n * sum(t >= end for t in T)  # the games of length >= end: a prefix of the batch
        state, trace = play(ga[:active], gb[:active], jax.tree.map(lambda x: x[:active], state),
                            noise[:active, start:end])
        segments.append(trace)
        start = end

    summaries = []
    for j, length in enumerate(T):
        rows = slice(j * n, (j + 1) * n)
        parts = [seg for seg, end in zip(segments, ends) if end <= length]
        trace = jax.tree.map(lambda *xs: jnp.concatenate([x[rows] for x in xs], axis=1), *parts)
        summaries.append(jax.vmap(lambda t: fitness.summarize(
            t.turn_a, t.turn_b, t.prediction_error_a, t.prediction_error_b, length, config.game.min_turn_hold))(trace))
    inverse = [order.index(i) for i in range(n_len)]
    return jax.tree.map(lambda *xs: jnp.stack([xs[i] for i in inverse]), *summaries)


def evaluate(pop_a, pop_b, key, config: Config) -> Evaluation:
    """Every agent of A against every agent of B, at every episode length; F_a = (1/P) sum_b mean_T score."""
    n_a, n_b = pop_a.shape[0], pop_b.shape[0]
    ia, ib = (x.ravel() for x in jnp.meshgrid(jnp.arange(n_a), jnp.arange(n_b), indexing="ij"))
    summary = play_games(pop_a[ia], pop_b[ib], key, config)
    games = jax.tree.map(lambda x: jnp.moveaxis(x, 0, -1).reshape(n_a, n_b, -1), summary)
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
