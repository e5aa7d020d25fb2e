"""What an agent senses of its partner, and the rear scope RS that defines whose turn it is.

Every function works elementwise on arrays of any shape (one game, or a batch on trailing axes). `observe`
is the engine's path: both agents of a game at once, from one arctan2 and one distance per pair; `sensor_inputs`
and `has_turn` are the same equations for one agent seen from the other, for the analyses and tests.
"""

from __future__ import annotations

from typing import NamedTuple

import jax.numpy as jnp
import numpy as np

from tt_jax.turn_taking.config import GameParams, NetworkParams
from tt_jax.turn_taking.model import fastmath
from tt_jax.turn_taking.model.vehicle import VehicleState

wrap = fastmath.wrap  # an angle mapped into [-pi, pi]


def bearing(me: VehicleState, other: VehicleState):
    """Direction to `other`, relative to my heading: 0 dead ahead, +-pi right behind."""
    return wrap(fastmath.atan2(other.y - me.y, other.x - me.x) - me.theta)


def distance(me: VehicleState, other: VehicleState):
    # sqrt of the sum of squares rather than jnp.hypot (5x slower on XLA:CPU): positions stay far below 1e18
    return jnp.sqrt((other.x - me.x) ** 2 + (other.y - me.y) ** 2)


def encode(bearing_to_partner, d, relative_heading, params: NetworkParams):
    """The three input neurons y_i (paper section 2.2): partner's bearing, distance and heading, relative to me.

    Each is encoded into [0, 1] so that the sigmoid prediction outputs can match it exactly:
        y_1 = 1/2 + bearing / 2 pi,   y_2 = d / (d + d0),   y_3 = 1/2 + wrap(theta_other - theta_me) / 2 pi.
    y_1 jumps between 0 and 1 where the bearing wraps, by default with the partner straight behind, which is
    where the partner sits while it has the turn; `bearing_wrap = "right"` moves the jump to the agent's right
    side: y_1 = 1/2 + wrap(bearing - pi/2) / 2 pi (0.25 dead ahead, 0.75 straight behind).
    Stacked on a leading axis: [3, ...].
    """
    if params.bearing_wrap == "right":
        bearing_to_partner = wrap(bearing_to_partner - np.pi / 2)
    y = 0.5 + bearing_to_partner * (1 / (2 * np.pi)), d / (d + params.distance_scale), \
        0.5 + relative_heading * (1 / (2 * np.pi))
    return jnp.stack(jnp.broadcast_arrays(*y))


def rear_scope(my_bearing_from_partner, d, params: GameParams):
    """Pos_me in RS_other: within distance r of my partner and within phi of the direction straight behind it."""
    return (jnp.abs(my_bearing_from_partner) >= np.pi - params.rear_scope_phi) & (d <= params.rear_scope_r)


def turn_flag(my_bearing_from_partner, partners_bearing_from_me, d, params: GameParams):
    """g(t) of paper eq. (9): I am inside my partner's rear scope RS and, by default, I face my partner
    (bearing within +-90 degrees).

    Requiring the agent with the turn to face its partner makes turns exclusive: if I am behind you and face
    you, you face away from me, so you cannot have the turn too (for phi < 90 deg). Without it, two agents back
    to back would both sit in each other's rear scope, which the paper rules out.
    """
    turn = rear_scope(my_bearing_from_partner, d, params)
    if params.require_facing:
        turn = turn & (jnp.abs(partners_bearing_from_me) < np.pi / 2)
    return turn


def sensor_inputs(me: VehicleState, other: VehicleState, params: NetworkParams):
    """y(t) of `me`: [3, ...]."""
    return encode(bearing(me, other), distance(me, other), wrap(other.theta - me.theta), params)


def in_rear_scope(me: VehicleState, other: VehicleState, params: GameParams):
    """Pos_me in RS_other, see `rear_scope`."""
    return rear_scope(bearing(other, me), distance(me, other), params)


def has_turn(me: VehicleState, other: VehicleState, params: GameParams):
    """g_me(t) of paper eq. (9), see `turn_flag`."""
    return turn_flag(bearing(other, me), bearing(me, other), distance(me, other), params)


class View(NamedTuple):
    """What the two agents of a game sense, and whose turn it is: agent a at index 0 of the agent axis, b at 1."""

    inputs: jnp.ndarray  # y(t) [3, 2, ...]
    turn: jnp.ndarray  # g(t) [2, ...]


def observe(agents: VehicleState, net: NetworkParams, game: GameParams) -> View:
    """Both agents' inputs and turn flags from their vehicle states (fields [2, ...]), with one arctan2 and one
    distance per pair: the direction from b to a is that from a to b plus pi."""
    a, b = (VehicleState(*(x[i] for x in agents)) for i in (0, 1))
    direction = fastmath.atan2(b.y - a.y, b.x - a.x)  # from a to b
    d = distance(a, b)
    bearing_ab, bearing_ba = wrap(direction - a.theta), wrap(direction + np.pi - b.theta)
    bearings = jnp.stack([bearing_ab, bearing_ba])  # each agent's bearing to its partner
    relative_heading = wrap(jnp.stack([b.theta - a.theta, a.theta - b.theta]))
    return View(inputs=encode(bearings, d, relative_heading, net),
                turn=turn_flag(bearings[::-1], bearings, d, game))
