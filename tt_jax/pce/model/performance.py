"""The performance of a trial and its aggregation over trials.

Follows pce/simulation.py `Simulation.compute_trial_performance` (DISTANCE: 1 - mean over steps of the agents'
ring distance / (length / 2); OVERLAPPING_STEPS: the steps, or fraction of steps, at which they are less than
`width` apart; with transient_period, only the second half of the steps) and the end of
`Simulation.run_simulation` (MIN or MEAN over the trials). The published runs use DISTANCE with MIN.
"""

from __future__ import annotations

import jax.numpy as jnp

from tt_jax.pce.config import PCEParams
from tt_jax.pce.model.dynamics import ring_distance


def trial_performance(positions, params: PCEParams):
    """positions [..., steps, 2] (before each step's move) -> performance [...]."""
    if params.performance.transient_period:
        positions = positions[..., params.trials.num_steps // 2:, :]
    # Environment.wrap_around_diff_array: np.diff along the agent axis, then the shorter way round
    delta = ring_distance(positions[..., 1], positions[..., 0], params.env.length)
    if params.performance.function == "DISTANCE":
        return 1 - jnp.mean(delta / (params.env.length / 2), axis=-1)
    overlapping = jnp.sum(delta < params.env.width, axis=-1).astype(positions.dtype)  # strictly less, unlike touch
    return overlapping / delta.shape[-1] if params.performance.normalize else overlapping


def aggregate(trial_performances, params: PCEParams):
    """[..., trials] -> [...]: the worst trial (MIN) or the mean trial (MEAN)."""
    if params.performance.aggregation == "MIN":
        return jnp.min(trial_performances, axis=-1)
    return jnp.mean(trial_performances, axis=-1)
