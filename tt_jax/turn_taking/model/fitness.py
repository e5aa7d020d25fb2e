"""Fitness (paper eqs. 7-11) and the turn statistics reported beside it.

Everything here works on one game's per-step flags and errors, masked to the game's length T, so that games
of different lengths can share one vmapped scan of max(T) steps.
"""

from __future__ import annotations

from typing import NamedTuple, Optional

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.turn_taking.config import FitnessParams


class GameSummary(NamedTuple):
    """One game of length T, reduced."""

    turn_a: jax.Array  # sum_t g_a(t): steps a had its turn
    turn_b: jax.Array
    prediction_error_a: jax.Array  # sum_t P_a(t)
    prediction_error_b: jax.Array
    switches: jax.Array  # role switches: the turn passed from one agent to the other and was held
    turn_runs: jax.Array  # how many separate stretches of turn (of either agent) the game had
    length: jax.Array  # T
    persistence_error_a: Optional[jax.Array] = None  # sum_t Q_a(t), the persistence forecast's error (None: not kept)
    persistence_error_b: Optional[jax.Array] = None


def summarize(turn_a, turn_b, prediction_error_a, prediction_error_b, length, min_hold: int,
              persistence_error_a=None, persistence_error_b=None) -> GameSummary:
    """Reduce per-step records [steps] to the first `length` steps (length may be traced). The persistence
    errors Q(t) are summed only where given (the "skill" form of F_predict needs them)."""
    mask = jnp.arange(turn_a.shape[0]) < length
    ga, gb = turn_a & mask, turn_b & mask
    switches, runs = role_switches(ga, gb, min_hold)
    series = (prediction_error_a, prediction_error_b)
    if persistence_error_a is not None:
        series += (persistence_error_a, persistence_error_b)
    sums = sum_in_order(*(jnp.where(mask, x, 0.0) for x in series))
    error_a, error_b = sums[:2]
    q_a, q_b = sums[2:] if persistence_error_a is not None else (None, None)
    return GameSummary(
        turn_a=jnp.sum(ga, dtype=jnp.float32),  # whole numbers: exact in any order
        turn_b=jnp.sum(gb, dtype=jnp.float32),
        prediction_error_a=error_a,
        prediction_error_b=error_b,
        switches=switches,
        turn_runs=runs,
        length=jnp.asarray(length, jnp.float32),
        persistence_error_a=q_a,
        persistence_error_b=q_b,
    )


def sum_in_order(*series):
    """Sums over time, added step by step. XLA may group a reduction's additions by the shape of the whole batch;
    summing in order makes a game's result independent of how many games share its call or device."""
    zeros = tuple(jnp.zeros((), x.dtype) for x in series)
    totals, _ = jax.lax.scan(lambda acc, x: (tuple(a + b for a, b in zip(acc, x)), None), zeros, series)
    return totals


def role_switches(turn_a, turn_b, min_hold: int):
    """Count exchanges of the turn, ignoring flicker (see `turn_holder`). Also returns the number of turn runs
    (stretches of consecutive g = 1 of either agent), so that (sum g_a + sum g_b) / runs is the mean holding time."""
    _, switched, run_started = turn_holder(turn_a, turn_b, min_hold)
    return jnp.sum(switched, dtype=jnp.float32), jnp.sum(run_started, dtype=jnp.float32)


def turn_holder(turn_a, turn_b, min_hold: int):
    """Per step: who holds the turn (-1 nobody yet, 0 a, 1 b), whether the turn switched at this step, and how
    many turn runs started at this step (0, 1 or 2).

    An agent *holds* the turn once it has been in its partner's rear scope for `min_hold` consecutive steps.
    A switch is counted when the holder changes from one agent to the other; steps when no-one has the turn
    are ignored, so a -> nobody -> a is no switch, and a turn that flickers at the scope's edge for a step or
    two is never held.
    """

    zero = jnp.int32(0)
    _, per_step = jax.lax.scan(lambda carry, flags: holder_step(carry, *flags, min_hold), (zero, zero, jnp.int32(-1)),
                               (turn_a, turn_b))
    return per_step


def holder_step(carry, ga, gb, min_hold: int):
    """One step of `turn_holder`: carry (run_a, run_b, holder) and the step's flags to (the next carry,
    (holder, switched, runs started))."""
    run_a, run_b, holder = carry
    started = (ga & (run_a == 0)).astype(jnp.int32) + (gb & (run_b == 0)).astype(jnp.int32)
    run_a = jnp.where(ga, run_a + 1, 0)
    run_b = jnp.where(gb, run_b + 1, 0)
    new_holder = jnp.where(run_a >= min_hold, 0, jnp.where(run_b >= min_hold, 1, holder))
    switched = (holder >= 0) & (new_holder != holder)
    return (run_a, run_b, new_holder), (new_holder, switched, started)


class Tally(NamedTuple):
    """A game's summary as it accumulates inside the game's own scan, step by step (`tally`): the same sums
    in the same order as `summarize` of the whole trace, without writing the trace and reading it back in
    a second scan. Counts are int32 (exact), the errors float32 sums started from 0."""

    turn_a: jax.Array
    turn_b: jax.Array
    prediction_error_a: jax.Array
    prediction_error_b: jax.Array
    switches: jax.Array
    turn_runs: jax.Array
    holder: tuple  # turn_holder's carry (run_a, run_b, holder)
    persistence_error_a: Optional[jax.Array] = None
    persistence_error_b: Optional[jax.Array] = None


def empty_tally(shape, persistence: bool) -> Tally:
    """The tally before a game's first step, for games of `shape`; the persistence sums kept if asked for."""
    count, error = jnp.zeros(shape, jnp.int32), jnp.zeros(shape, jnp.float32)
    return Tally(count, count, error, error, count, count, (count, count, jnp.full(shape, -1, jnp.int32)),
                 *((error, error) if persistence else ()))


def tally(t: Tally, turn_a, turn_b, prediction_error_a, prediction_error_b, min_hold: int,
          persistence_error_a=None, persistence_error_b=None) -> Tally:
    """`t` with one more step's flags and errors added (`summarize`'s sums, in step order)."""
    holder, (_, switched, started) = holder_step(t.holder, turn_a, turn_b, min_hold)
    persistence = () if t.persistence_error_a is None else (t.persistence_error_a + persistence_error_a,
                                                             t.persistence_error_b + persistence_error_b)
    return Tally(t.turn_a + turn_a, t.turn_b + turn_b, t.prediction_error_a + prediction_error_a,
                 t.prediction_error_b + prediction_error_b, t.switches + switched, t.turn_runs + started, holder,
                 *persistence)


def tallied_summary(t: Tally, length) -> GameSummary:
    """The GameSummary of a finished tally: `summarize`'s fields, bit for bit."""
    as_float = lambda x: x.astype(jnp.float32)  # counts far below 2^24: exact in float32
    return GameSummary(
        turn_a=as_float(t.turn_a), turn_b=as_float(t.turn_b), prediction_error_a=t.prediction_error_a,
        prediction_error_b=t.prediction_error_b, switches=as_float(t.switches), turn_runs=as_float(t.turn_runs),
        length=jnp.full(t.turn_a.shape, length, jnp.float32), persistence_error_a=t.persistence_error_a,
        persistence_error_b=t.persistence_error_b)


def turn_fitness(summary: GameSummary):
    """F_turn = sum_t g_a(t) x sum_t g_b(t), eq. (8)."""
    return summary.turn_a * summary.turn_b


def relative_precision(prediction_error, persistence_error):
    """rho = sum Q / (sum P + sum Q) in [0, 1]: 1 for a perfect predictor, 1/2 for one exactly as good as the
    persistence forecast y(t+1) = y(t), -> 0 for one far worse; a monotone map of the skill 1 - P/Q
    (rho = 1 / (2 - skill)) that stays bounded, so a hopeless early predictor cannot dominate the fitness.
    A game in which nothing moved and nothing was mispredicted (P = Q = 0) counts as persistence-level, 1/2.
    Plain arithmetic, so that it runs as NumPy on the host (`evaluate.score`) as well as traced."""
    eps = 1e-12  # far below any sum of float32 squared errors that is not exactly 0
    return (persistence_error + eps) / (prediction_error + persistence_error + 2 * eps)


def _log(x):
    """log of NumPy values as NumPy (the fitness is scored on the host, `evaluate.score`), of traced ones as JAX."""
    return np.log(x) if isinstance(x, (np.ndarray, np.generic)) else jnp.log(x)


def log_precision(prediction_error, length, floor: float):
    """-log(mean_t P(t) + floor): the log of a game's mean prediction error, negated; every halving of the error
    earns the same, log 2, wherever it starts. `floor` bounds what a perfect predictor can earn."""
    return -_log(prediction_error / length + floor)


def log_skill(prediction_error, persistence_error, length, floor: float):
    """log((mean Q + floor) / (mean P + floor)): 0 for a predictor exactly as good as persistence y(t+1) = y(t),
    log 2 for one with half its error, negative for worse; unbounded below, so hopeless early predictors are
    still told apart by how hopeless they are."""
    return _log(persistence_error / length + floor) - _log(prediction_error / length + floor)


def predict_fitness(summary: GameSummary, form: str = "product", floor: float = 1e-4):
    """F_predict = -sum_t P_a(t) x sum_t P_b(t), eq. (10); with form "sum", -(sum_t P_a(t) + sum_t P_b(t)), in
    which one agent's good prediction no longer hides the other's bad one; with form "skill", rho_a x rho_b
    (`relative_precision`): errors relative to the persistence forecast, so the easy part of a prediction
    (the partner is about where it was) earns nothing, a still pair (Q ~ 0) earns nothing, and the product,
    like the paper's, needs both agents to predict. It lies in [0, 1], the turn term's scale. Form "log" is the
    log of the paper's product per step, -(log(mean P_a + floor) + log(mean P_b + floor)) / 2, which ranks
    prediction like eq. (10) but weighs relative, not absolute, improvements; form "log_skill" is the same
    relative to persistence, (log((mean Q_a + floor) / (mean P_a + floor)) + the same for b) / 2 (`log_skill`).
    The three forms other than the paper's are scale-free in T and never divided by it (`game_score`)."""
    if form == "log":  # the log of the paper's product, per step: -(log mean P_a + log mean P_b) / 2
        return (log_precision(summary.prediction_error_a, summary.length, floor)
                + log_precision(summary.prediction_error_b, summary.length, floor)) / 2
    if form == "log_skill":
        return (log_skill(summary.prediction_error_a, summary.persistence_error_a, summary.length, floor)
                + log_skill(summary.prediction_error_b, summary.persistence_error_b, summary.length, floor)) / 2
    if form == "skill":
        return (relative_precision(summary.prediction_error_a, summary.persistence_error_a)
                * relative_precision(summary.prediction_error_b, summary.persistence_error_b))
    if form == "sum":
        return -(summary.prediction_error_a + summary.prediction_error_b)
    return -summary.prediction_error_a * summary.prediction_error_b


def reads_persistence(params: FitnessParams) -> bool:
    """Whether any form the run scores by (before or after its stage) reads the persistence errors sum Q."""
    return bool({params.predict_form, params.stage_form} & {"skill", "log_skill"})


def turn_performance(summary: GameSummary):
    """F_turn normalised to [0, 1] by its maximum (T/2)^2, reached when each agent has the turn half the time."""
    return turn_fitness(summary) / (summary.length / 2) ** 2


def game_score(summary: GameSummary, params: FitnessParams):
    """s1 F_turn + s2 F_predict for one game: the summand of eq. (7). It is symmetric in a and b.

    With `normalize_per_length`, F_turn is divided by (T/2)^2 and F_predict by T^2 (by T for the "sum" form),
    so that the games of T = 500, 1000 and 1500 weigh equally and s1, s2 do not depend on T. (The "skill" form is
    a ratio of sums over the same steps: it does not depend on T and is never divided.)
    """
    turn, predict = turn_fitness(summary), predict_fitness(summary, params.predict_form, params.predict_floor)
    if params.normalize_per_length:
        steps = {"product": summary.length**2, "sum": summary.length}.get(params.predict_form, 1.0)
        turn, predict = turn / (summary.length / 2) ** 2, predict / steps
    return params.s1 * turn + params.s2 * predict


def turn_share_a(summary: GameSummary):
    """Fraction of all turn time that a held: 0.5 is an even exchange, 0 or 1 a one-sided pair."""
    total = summary.turn_a + summary.turn_b
    return jnp.where(total > 0, summary.turn_a / jnp.maximum(total, 1.0), 0.5)


def mean_hold(summary: GameSummary):
    """Mean length of a stretch of turn, in steps (0 where no-one ever had the turn)."""
    return (summary.turn_a + summary.turn_b) / jnp.maximum(summary.turn_runs, 1.0)
