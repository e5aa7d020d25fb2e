"""Replaying archived agents: many games in one vmapped, compiled call, for the analyses and the calibration.

Evolution only keeps per-game summaries; an analysis replays the games it needs with full traces. Every game
here starts from the config's start placement; noise is off unless an amplitude is given (paper section 4).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.turn_taking.batch import evaluate
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import fitness, game


@functools.partial(jax.jit, static_argnames=("config", "steps", "record"))
def play_pairs(genomes_a, genomes_b, keys, noise_amplitude, config: Config, steps: int, record: bool = True):
    """Games of the row pairs of genomes_a [N, D] and genomes_b [N, D], each with its own key [N] and noise
    amplitude [N] (0 for a noise-free game). Returns a Trace with fields [N, steps]."""
    noise = jax.vmap(lambda k, amp: game.sensor_noise(k, steps, amp))(keys, noise_amplitude)
    return jax.vmap(lambda a, b, z: game.rollout(a, b, z, config, record))(genomes_a, genomes_b, noise)


class PairStatistics(NamedTuple):
    """What the targets of the turn-taking issue ask of a pair, per game."""

    turn_performance: np.ndarray  # sum g_a x sum g_b / (T/2)^2
    switches: np.ndarray  # role switches (held for min_turn_hold steps)
    turn_share_a: np.ndarray  # a's share of all turn time (0.5: even)
    mean_hold: np.ndarray  # mean length of a stretch of turn, in steps


def pair_statistics(trace: game.Trace, config: Config) -> PairStatistics:
    """Statistics of games traced over their whole length (fields [..., steps])."""
    return _of_summaries(_summaries(trace.turn_a, trace.turn_b, trace.prediction_error_a,
                                    trace.prediction_error_b, config))


def _of_summaries(s: fitness.GameSummary) -> PairStatistics:
    # the ratios op by op, as they always were: fused into one compiled call they may round differently
    return PairStatistics(*(np.asarray(x) for x in (fitness.turn_performance(s), s.switches,
                                                    fitness.turn_share_a(s), fitness.mean_hold(s))))


@functools.partial(jax.jit, static_argnames="config")
def _summaries(turn_a, turn_b, prediction_error_a, prediction_error_b, config: Config):
    """fitness.summarize of every game in one compiled call (counts of steps and switches: exact whatever the
    fusion). Op by op, the role switches' scan was traced and compiled again at every call (a new closure each
    time): most of the time of a coupling matrix's batches."""
    steps = turn_a.shape[-1]
    summarize = lambda ta, tb, pa, pb: fitness.summarize(ta, tb, pa, pb, steps, config.game.min_turn_hold)
    for _ in range(turn_a.ndim - 1):
        summarize = jax.vmap(summarize)
    return summarize(turn_a, turn_b, prediction_error_a, prediction_error_b)


@functools.partial(jax.jit, static_argnames="config")
def _trailing_summaries(genomes_a, genomes_b, keys, config: Config):
    return evaluate.play_games(genomes_a, genomes_b, keys[None], config)


def statistics(genomes_a, genomes_b, keys, noise_amplitude: float, config: Config, steps: int,
               batch: int, progress=None) -> PairStatistics:
    """PairStatistics of the row pairs' games (rows of genomes_a, genomes_b [N, D], keys [N]: one game each),
    in compiled calls of `batch` games whatever N (the last call wraps round to the first rows: one shape).

    The games are those play_pairs plays, key for key, but laid out as evolution plays them (the batch on the
    trailing axis, noise drawn step by step: evaluate.play_games), which XLA:CPU runs faster (timed by
    benchmarks/replay_layout.py); every statistic is a count or a ratio of counts, so equal to pair_statistics'
    (tests/test_replay.py). `progress` (iterable, total, desc) wraps the loop over the calls, e.g. a tqdm."""
    n = len(genomes_a)
    games = config.replace(game={"episode_lengths": [steps], "sensor_noise": float(noise_amplitude)})
    out = [np.empty(n) for _ in PairStatistics._fields]
    starts = range(0, n, batch)
    for start in (starts if progress is None else progress(starts, len(starts), "games")):
        rows = np.arange(start, start + batch) % n
        s = jax.tree.map(lambda x: x[0], _trailing_summaries(genomes_a[rows], genomes_b[rows], keys[rows], games))
        keep = slice(0, min(batch, n - start))
        for o, v in zip(out, _of_summaries(s)):
            o[rows[keep]] = v[keep]
    return PairStatistics(*out)


def best_pair_statistics(genome_a, genome_b, config: Config, steps: int = 1000, noise_amplitude: float = 0.0,
                         repeats: int = 1, seed: int = 0) -> PairStatistics:
    """One pair, `repeats` games (with different noise when noise_amplitude > 0)."""
    keys = jax.random.split(jax.random.PRNGKey(seed), repeats)
    a, b = (jnp.broadcast_to(jnp.asarray(g), (repeats, len(g))) for g in (genome_a, genome_b))
    trace = play_pairs(a, b, keys, jnp.full(repeats, noise_amplitude, jnp.float32), config, steps, record=False)
    return pair_statistics(trace, config)
