"""The ghost: a partner that moves exactly as it once did, but no longer reacts (the PCE toolkit's ghost mode,
pce/environment.py `make_one_step(..., ghost_index, ghost_pos_trial)` and pce/simulation.py `prepare_trial`).

In the toolkit, the ghost agent's position at every step is read from a recording of an earlier simulation of
the same pair, and the live agent senses it (and its shadow) as it would the partner. Replayed unchanged, a
ghost game is the live game, step for step (tested): what separates the two is only whether the partner reacts
to what the live agent does. So the study moves the live agent: its start position is displaced by `shift`
units along the ring (`ghost_study`), and it then plays (a) its live partner, both starting as in the trial
but for the shift, and (b) the ghost of that partner, recorded in the unshifted trial. A pair whose
coordination is mutual finds the live partner again and loses the ghost, the paradigm's claim
(Auvray, Lenay & Stewart 2009; Di Paolo, Rohde & Iizuka 2008). Both conditions are scored by the fraction of
steps the two bodies overlap (the toolkit allows only OVERLAPPING_STEPS with a ghost) and by the DISTANCE
performance, each averaged over trials.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.pce.config import PCEParams
from tt_jax.pce.model import dynamics, trials


def trial_with_ghost(pair: dynamics.Phenotype, start, objects, reverse, params: PCEParams, ghost: int, recorded):
    """One trial in which agent `ghost` (0 or 1) does not act and sits at recorded[s] at every step s
    ([num_steps] positions, each before that step's move, as `dynamics.trial` returns them); the other agent acts
    as in `dynamics.trial`. Returns the positions [num_steps, 2]."""
    a = params.agent
    start = start.at[ghost].set(recorded[0])
    y0 = jnp.full((2, a.num_neurons), a.init_state, start.dtype)
    state0 = dynamics.AgentState(y0, jax.vmap(dynamics.ctrnn_output)(y0, pair))
    act = jax.vmap(dynamics.agent_step, in_axes=(0, 0, 0, 0, None))
    last = params.trials.num_steps - 1

    def step(carry, s):
        pos, state = carry
        state, velocity = act(state, dynamics.touch(pos, objects, params.env), pair, reverse, a.step_size)
        moved = jnp.remainder(pos + velocity, params.env.length)
        return (moved.at[ghost].set(recorded[jnp.minimum(s + 1, last)]), state), pos

    _, positions = jax.lax.scan(step, (start, state0), jnp.arange(params.trials.num_steps))
    return positions


def overlap_fraction(positions, params: PCEParams):
    """OVERLAPPING_STEPS, normalised: the fraction of steps the two bodies are less than `width` apart."""
    delta = dynamics.ring_distance(positions[..., 1], positions[..., 0], params.env.length)
    return jnp.mean((delta < params.env.width).astype(positions.dtype), axis=-1)


def distance_performance(positions, params: PCEParams):
    """DISTANCE: 1 - the mean ring distance over half the ring."""
    delta = dynamics.ring_distance(positions[..., 1], positions[..., 0], params.env.length)
    return 1 - jnp.mean(delta / (params.env.length / 2), axis=-1)


class GhostStudy(NamedTuple):
    shifts: np.ndarray  # [K] displacements of the live agent's start, in ring units
    overlap_live: np.ndarray  # [pairs, K, trials]: fraction of steps overlapping the live partner
    overlap_ghost: np.ndarray  # [pairs, K, trials]: ... overlapping the ghost
    distance_live: np.ndarray  # [pairs, K, trials]: DISTANCE performance with the live partner
    distance_ghost: np.ndarray


@functools.partial(jax.jit, static_argnames=("params", "ghost"))
def _study(genotypes_a, genotypes_b, agents, objects, reverse, shifts, params: PCEParams, ghost: int):
    live = 1 - ghost

    def pair(ga, gb):
        ph = jax.vmap(dynamics.phenotype, in_axes=(0, None))(jnp.stack([ga, gb]), params.agent)
        play = jax.vmap(dynamics.trial, in_axes=(None, 0, 0, 0, None))
        recorded = play(ph, agents, objects, reverse, params)[..., ghost]  # [trials, steps]: the unshifted game

        def shifted(shift):
            moved = agents.at[:, live].set(jnp.remainder(agents[:, live] + shift, params.env.length))
            with_live = play(ph, moved, objects, reverse, params)
            with_ghost = jax.vmap(trial_with_ghost, in_axes=(None, 0, 0, 0, None, None, 0))(
                ph, moved, objects, reverse, params, ghost, recorded)
            return (overlap_fraction(with_live, params), overlap_fraction(with_ghost, params),
                    distance_performance(with_live, params), distance_performance(with_ghost, params))

        return jax.lax.map(shifted, shifts)

    return jax.lax.map(lambda g: pair(*g), (genotypes_a, genotypes_b), batch_size=8)


def ghost_study(params: PCEParams, genotypes_a, genotypes_b, shifts, ghost: int = 1) -> GhostStudy:
    """Every pair ([pairs, G] each) on every trial, with the live agent (the one that is not `ghost`) started
    `shift` units further along the ring, against its live partner and against the partner's ghost."""
    if ghost not in (0, 1):
        raise ValueError(f"ghost must be agent 0 or 1, got {ghost}")
    start = trials.starts(params)
    with jax.enable_x64(True):
        out = _study(jnp.asarray(genotypes_a, jnp.float64), jnp.asarray(genotypes_b, jnp.float64),
                     jnp.asarray(start.agents), jnp.asarray(start.objects), jnp.asarray(start.reverse),
                     jnp.asarray(shifts, jnp.float64), params, ghost)
        return GhostStudy(np.asarray(shifts, float), *(np.asarray(x) for x in out))
