"""The numbers of a perceptual crossing run's ring player (tt_jax.tasks.PERCEPTUAL_CROSSING), as plain
JSON-ready values: for the best pair of each chosen generation, its aggregate and per-trial performance and some
of its trials step by step (`tt_jax.pce.batch.trace`: the agents, their shadows, the objects and what each sensor
touched), for the page's ring.js. The history and the analyses are the turn-taking report's
(`tt_jax.report.data.collect`, which dispatches on the run's task and calls `games` here)."""

from __future__ import annotations

import numpy as np

from tt_jax.pce.batch import evaluate, trace
from tt_jax.run import select

# Positions to 0.01 of a unit (the ring is 300 long, bodies touch within 4): a step's move (a difference of two
# motor outputs, at most 9 with the default gains) stays readable, and whole numbers compress well.
POSITION_SCALE = 100

HISTORY_PLOTS = {
    "Fitness": ("best_fitness_a", "best_fitness_b", "mean_fitness_a", "mean_fitness_b"),
    "Best pair's performance": ("pair_performance", "pair_mean_trial", "pair_best_trial"),
}

# One small integer per step: bit 0 an agent's sensor (model.touch), bits 1-3 what it touched (trace.CONTACTS: its
# partner, its partner's shadow, an object); agent a in bits 0-3, agent b in bits 4-7.
AGENT_BITS = 4


def ring_coded(positions, length: float) -> list[int]:
    """Positions on the ring, fixed-point (x POSITION_SCALE), as the first value and then step-to-step differences
    of the unrolled path: a wrap past 0 is then the small step it was, not a jump of almost `length`. The page
    takes the running sum modulo `length`, which is the position however a step was unrolled; rounding before
    differencing keeps that sum exact (no drift)."""
    unrolled = np.unwrap(np.asarray(positions, np.float64), period=length)
    return np.diff(np.round(unrolled * POSITION_SCALE).astype(np.int64), prepend=0).tolist()


def flags(sensor, contacts) -> list[int]:
    """sensor [steps, 2], contacts [steps, 2, 3] -> one integer per step (AGENT_BITS)."""
    per_agent = np.asarray(sensor, np.int64)
    for c in range(len(trace.CONTACTS)):
        per_agent = per_agent | np.asarray(contacts[..., c], np.int64) << (c + 1)
    return (per_agent[:, 0] | per_agent[:, 1] << AGENT_BITS).tolist()


def encode_trial(t: trace.Trace, pair: int, j: int, number: int, performance: float, length: float) -> dict:
    """Recorded trial j (the run's trial `number`) of pair `pair`, for the page. Positions and shadows have
    `steps` entries, entry t being where they are when step t's sensor reads (model.trial), flags one per step."""
    pos, shade = t.positions[pair, j], t.shadows[pair, j]
    no_shadow = bool(np.isnan(shade).all())
    return dict(trial=number, performance=float(performance), reverse=t.reverse[j].tolist(),
                objects=np.round(t.objects[j], 2).tolist(), a=ring_coded(pos[:, 0], length),
                b=ring_coded(pos[:, 1], length),
                shadow_a=None if no_shadow else ring_coded(shade[:, 0], length),
                shadow_b=None if no_shadow else ring_coded(shade[:, 1], length),
                flags=flags(t.sensor[pair, j], t.contacts[pair, j]))


def games(run, generations, chosen) -> dict:
    """The best pair of each generation: its performance over every trial (evaluate_pairs: what the evolution
    scored) and the `chosen` trials (trace.trial_indices) step by step."""
    params = run.config.pce
    a, b = select.best_pairs(run, generations)
    scored = evaluate.evaluate_pairs(params, a, b)
    recorded = trace.record(a, b, params, chosen)
    pairs = [dict(performance=float(scored.performance[i]), trial_performance=scored.trials[i].tolist(),
                  trials=[encode_trial(recorded, i, j, k, scored.trials[i, k], params.env.length)
                          for j, k in enumerate(chosen)])
             for i in range(len(generations))]
    return dict(generations=list(generations), steps=params.trials.num_steps, trials=list(chosen), pairs=pairs)


def settings(config) -> dict:
    """What the page says about the game and needs to draw it."""
    p = config.pce
    return dict(structure=config.ga.structure, length=p.env.length, width=p.env.width,
                shadow_delta=p.env.shadow_delta, no_shadow=p.env.no_shadow,
                objects_facing_agents=p.env.objects_facing_agents, num_objects=p.env.num_objects,
                num_trials=p.trials.num_trials, num_steps=p.trials.num_steps, function=p.performance.function,
                aggregation=p.performance.aggregation, transient_period=p.performance.transient_period,
                contacts=list(trace.CONTACTS), agent_bits=AGENT_BITS)
