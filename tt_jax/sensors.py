"""What an agent senses of its partner, and the rear scope RS that defines whose turn it is."""

from __future__ import annotations

import jax.numpy as jnp

from tt_jax.config import GameParams, NetworkParams
from tt_jax.vehicle import VehicleState


def wrap(angle):
    """An angle mapped into [-pi, pi)."""
    return (angle + jnp.pi) % (2 * jnp.pi) - jnp.pi


def bearing(me: VehicleState, other: VehicleState):
    """Direction to `other`, relative to my heading: 0 dead ahead, +-pi right behind."""
    return wrap(jnp.arctan2(other.y - me.y, other.x - me.x) - me.theta)


def distance(me: VehicleState, other: VehicleState):
    return jnp.hypot(other.x - me.x, other.y - me.y)


def sensor_inputs(me: VehicleState, other: VehicleState, params: NetworkParams):
    """The three input neurons y_i (paper section 2.2): partner's bearing, distance and heading, relative to me.

    Each is encoded into [0, 1] so that the sigmoid prediction outputs can match it exactly:
        y_1 = 1/2 + bearing / 2 pi,   y_2 = d / (d + d0),   y_3 = 1/2 + wrap(theta_other - theta_me) / 2 pi.
    """
    d = distance(me, other)
    return jnp.stack(
        [
            0.5 + bearing(me, other) / (2 * jnp.pi),
            d / (d + params.distance_scale),
            0.5 + wrap(other.theta - me.theta) / (2 * jnp.pi),
        ],
        axis=-1,
    )


def in_rear_scope(me: VehicleState, other: VehicleState, params: GameParams):
    """Pos_me in RS_other: within distance r of `other` and within phi of the direction straight behind it."""
    behind = jnp.abs(bearing(other, me)) >= jnp.pi - params.rear_scope_phi
    return behind & (distance(me, other) <= params.rear_scope_r)


def has_turn(me: VehicleState, other: VehicleState, params: GameParams):
    """g_me(t) of paper eq. (9): I am inside my partner's rear scope (and, by default, facing my partner).

    Requiring the agent with the turn to face its partner (bearing within +-90 degrees) makes turns exclusive:
    if I am behind you and face you, you face away from me, so you cannot have the turn too (for phi < 90 deg).
    Without it, two agents back to back would both sit in each other's rear scope, which the paper rules out.
    """
    turn = in_rear_scope(me, other, params)
    if params.require_facing:
        turn = turn & (jnp.abs(bearing(me, other)) < jnp.pi / 2)
    return turn
