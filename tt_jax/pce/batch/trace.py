"""A pair's trials step by step, for showing them (the report's ring player, `tt_jax.report.ring`): where the two
agents and their shadows are at every step, where the objects are, and what each agent's sensor touches.

The positions are `dynamics.trial`'s, the sensor is `dynamics.touch` of them: what is shown is the game that was
scored. `contacts` splits the sensor's reading into its three causes (the partner's body, the partner's shadow,
an object), each tested as `dynamics.touch` tests it, so that a picture can say what was felt; their union is the
sensor (tested), which keeps the split honest if `dynamics.touch` changes.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.config import ConfigError
from tt_jax.pce.config import EnvParams, PCEParams
from tt_jax.pce.model import dynamics, trials

CONTACTS = ("partner", "shadow", "object")  # the last axis of Trace.contacts


class Trace(NamedTuple):
    positions: np.ndarray  # [pairs, trials, steps, 2] float64: each agent's position before that step's move
    shadows: np.ndarray  # [pairs, trials, steps, 2]: each agent's shadow (what its partner can touch); NaN without
    objects: np.ndarray  # [trials, num_objects]: fixed during a trial (object i faces agent i where they face)
    reverse: np.ndarray  # [trials, 2] bool: the agent faces out (its velocity negated)
    sensor: np.ndarray  # [pairs, trials, steps, 2] bool: dynamics.touch, what each agent's brain got at that step
    contacts: np.ndarray  # [pairs, trials, steps, 2, 3] bool: what it touched, by CONTACTS


def shadow(pos, env: EnvParams):
    """Where each agent's shadow is: `shadow_delta` behind it on the ring (dynamics.touch's partner_shadow)."""
    return jnp.remainder(pos - env.shadow_delta, env.length)


def contacts(pos, objects, env: EnvParams):
    """[2, 3] bool: agent a within `width` of its partner's body, of its partner's shadow, of its object (or of any
    object where objects do not face agents); dynamics.touch's three terms, kept apart. pos [2], objects [O]."""
    partner = pos[::-1]
    near = lambda other: dynamics.ring_distance(pos, other, env.length) <= env.width
    body = near(partner)
    shade = jnp.zeros(2, bool) if env.no_shadow else near(shadow(partner, env))
    if env.objects_facing_agents:
        thing = near(objects)
    elif objects.shape[0]:
        thing = jnp.any(dynamics.ring_distance(pos[:, None], objects[None, :], env.length) <= env.width, axis=1)
    else:
        thing = jnp.zeros(2, bool)
    return jnp.stack([body, shade, thing], axis=-1)


@functools.partial(jax.jit, static_argnames="params")
def _record(genotypes, agents, objects, reverse, params: PCEParams):
    env = params.env

    def one(pair_genotypes, start, things, rev):
        ph = jax.vmap(dynamics.phenotype, in_axes=(0, None))(pair_genotypes, params.agent)
        pos = dynamics.trial(ph, start, things, rev, params)  # [steps, 2]
        sensed = jax.vmap(dynamics.touch, in_axes=(0, None, None))(pos, things, env) > 0
        felt = jax.vmap(contacts, in_axes=(0, None, None))(pos, things, env)
        shade = jnp.full_like(pos, jnp.nan) if env.no_shadow else shadow(pos, env)
        return pos, shade, sensed, felt

    per_trial = jax.vmap(one, in_axes=(None, 0, 0, 0))
    return jax.vmap(per_trial, in_axes=(0, None, None, None))(genotypes, agents, objects, reverse)


def trial_indices(text: str | None, params: PCEParams, default: int = 4) -> list[int]:
    """The trials named by `text`: 'all' or a comma list of trial numbers (0-based); None: the first `default`
    (or all, where there are fewer). Bad input is a ConfigError with one line."""
    n = params.trials.num_trials
    if text is None:
        return list(range(min(default, n)))
    text = text.strip()
    if text == "all":
        return list(range(n))
    try:
        chosen = [int(x) for x in text.split(",")]
    except ValueError:
        raise ConfigError(f"--trials must be 'all' or a comma list of trial numbers like 0,1,5, got {text!r}") from None
    bad = [k for k in chosen if not 0 <= k < n]
    if bad:
        raise ConfigError(f"--trials: trial {bad[0]} does not exist; this run plays trials 0..{n - 1}")
    return sorted(set(chosen))


def record(genotypes_a, genotypes_b, params: PCEParams, chosen=None) -> Trace:
    """Pair k is (genotypes_a[k], genotypes_b[k]) ([pairs, G] each), as in evaluate.play_pairs; `chosen`: which
    of the trials (trials.starts) to record (None: all). In float64, inside a scoped jax.enable_x64, as the
    evolution computed them."""
    size = dynamics.genotype_size(params.agent.num_neurons)
    ga, gb = np.asarray(genotypes_a, np.float64), np.asarray(genotypes_b, np.float64)
    if ga.ndim != 2 or ga.shape != gb.shape or ga.shape[1] != size:
        raise ConfigError(f"genotypes must be two [pairs, {size}] arrays for {params.agent.num_neurons} neurons, "
                          f"got {list(ga.shape)} and {list(gb.shape)}")
    start = trials.starts(params)
    chosen = np.arange(params.trials.num_trials) if chosen is None else np.asarray(chosen, int)
    agents, objects, reverse = start.agents[chosen], start.objects[chosen], start.reverse[chosen]
    with jax.enable_x64(True):
        out = _record(jnp.stack([jnp.asarray(ga), jnp.asarray(gb)], axis=1), jnp.asarray(agents),
                      jnp.asarray(objects), jnp.asarray(reverse), params)
        pos, shade, sensed, felt = (np.asarray(x) for x in out)
    return Trace(pos, shade, objects, reverse, sensed, felt)
