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
from tt_jax.study import decision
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


# --- the study's numbers: per run, and across runs by the one decision rule -------------------------------------

def summarize(study, name: str, recorded) -> dict:
    """Per shift: the pairs' means over trials, live against ghost, and how many pairs lose the ghost; the same
    for the run's best pair (the highest performance the toolkit recorded), the evolved solution itself (the
    final population also holds its untested mutants)."""
    from scipy import stats

    rows = []
    for k, shift in enumerate(study.shifts):
        live, ghost = study.overlap_live[:, k].mean(-1), study.overlap_ghost[:, k].mean(-1)  # [pairs]
        d_live, d_ghost = study.distance_live[:, k].mean(-1), study.distance_ghost[:, k].mean(-1)
        diff = live - ghost
        test = stats.wilcoxon(live, ghost, alternative="greater") if np.any(diff != 0) else None
        best = int(np.argmax(recorded))
        rows.append(dict(shift=float(shift), overlap_live=float(live.mean()), overlap_ghost=float(ghost.mean()),
                         best_pair=best, best_pair_overlap_live=float(live[best]),
                         best_pair_overlap_ghost=float(ghost[best]),
                         best_pair_distance_live=float(d_live[best]), best_pair_distance_ghost=float(d_ghost[best]),
                         median_overlap_difference=float(np.median(diff)),
                         pairs_live_above_ghost=int((diff > 0).sum()), pairs_equal=int((diff == 0).sum()),
                         wilcoxon_p_within_run=None if test is None else float(test.pvalue),
                         distance_live=float(d_live.mean()), distance_ghost=float(d_ghost.mean()),
                         per_pair_overlap_live=[round(float(x), 6) for x in live],
                         per_pair_overlap_ghost=[round(float(x), 6) for x in ghost]))
    return dict(run=name, pairs=int(study.overlap_live.shape[0]), trials=int(study.overlap_live.shape[-1]),
                best_pair_recorded_performance=float(np.max(recorded)), shifts=rows)


def crossing_floor(params) -> float:
    """Twice the overlap of two bodies placed independently at random on the ring (they overlap when less than
    `width` apart: a fraction 2 width / length of the time, 8/300 = 0.027 in the toolkit's settings). A best pair
    that overlaps its live partner no more than this has not evolved crossing: there is no interaction for the
    ghost to disturb, and the effect is undefined for its run (as the rule's "seeds where the effect is defined")."""
    return 2 * (2 * params.env.width / params.env.length)


BAND = 0.05  # a negligible difference of two overlap fractions: the plan's band for fractions


def seed_level(results, shifts, floors) -> dict:
    """Per shift > 0: each run's best pair, overlap with the live partner minus overlap with the ghost, defined
    where that pair overlaps its live partner more than its run's `crossing_floor` (floors, one per run); then
    the confirmatory study's one rule (docs/preregistration.md, tt_jax.study.decision): k of n runs above 0
    (ties dropped), the median with its bootstrap interval, the two-sided sign test, Holm over the shifts and
    the verdict word."""
    rows = []
    for k, shift in enumerate(shifts):
        if shift == 0:
            continue
        effects = {r["run"]: (row["best_pair_overlap_live"] - row["best_pair_overlap_ghost"]
                              if row["best_pair_overlap_live"] > floor else None)
                   for r, row, floor in zip(results, [r["shifts"][k] for r in results], floors)}
        rows.append(dict(name=f"{shift:g}", family="ghost shifts", null=0.0, band=BAND, effects=effects,
                         runs_without_crossing=[name for name, e in effects.items() if e is None],
                         **decision.summarise(effects, 1, null=0.0)))
    return {r["name"]: r for r in decision.decide(rows)}
