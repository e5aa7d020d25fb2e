import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.turn_taking.config import GameParams, NetworkParams
from tt_jax.turn_taking.model import sensors, vehicle

G = GameParams(rear_scope_r=50.0, rear_scope_phi=math.pi / 4)  # the points below are placed for these
B = vehicle.initial_state(0.0, 0.0, 0.0)  # the partner, at the origin, facing +x


def agent(x, y, theta=0.0):
    return vehicle.initial_state(x, y, theta)


@pytest.mark.parametrize(
    "x, y, inside",
    [
        (-30.0, 0.0, True),  # straight behind, within r
        (-30.0, 10.0, True),  # 18 degrees off the back, within phi
        (-49.0, 0.0, True),
        (30.0, 0.0, False),  # in front
        (0.0, 30.0, False),  # beside
        (-60.0, 0.0, False),  # behind but beyond r
        (-10.0, 20.0, False),  # 63 degrees off the back: outside phi
    ],
)
def test_rear_scope_on_hand_placed_points(x, y, inside):
    assert bool(sensors.in_rear_scope(agent(x, y), B, G)) is inside


def test_turn_needs_facing_the_partner():
    assert bool(sensors.has_turn(agent(-30.0, 0.0, 0.0), B, G))  # behind b, facing b
    assert not bool(sensors.has_turn(agent(-30.0, 0.0, math.pi), B, G))  # behind b, back to back


def test_turns_are_exclusive_for_random_placements():
    key = jax.random.PRNGKey(0)
    kx, kt = jax.random.split(key)
    xy = jax.random.uniform(kx, (2, 2, 200_000), minval=-60, maxval=60)
    theta = jax.random.uniform(kt, (2, 200_000), minval=-math.pi, maxval=math.pi)
    a = vehicle.initial_state(xy[0, 0], xy[0, 1], theta[0])
    b = vehicle.initial_state(xy[1, 0], xy[1, 1], theta[1])
    ga, gb = sensors.has_turn(a, b, G), sensors.has_turn(b, a, G)
    assert int(ga.sum()) > 100 and int(gb.sum()) > 100  # the test places plenty of agents in a turn
    assert not bool(jnp.any(ga & gb))
    # without the facing rule, back-to-back agents are in each other's scope at once
    loose = GameParams(require_facing=False)
    assert bool(jnp.any(sensors.has_turn(a, b, loose) & sensors.has_turn(b, a, loose)))


def test_sensor_inputs_encode_bearing_distance_heading():
    net = NetworkParams()
    me = agent(0.0, 0.0, 0.0)
    ahead = sensors.sensor_inputs(me, agent(100.0, 0.0, math.pi / 2), net)
    np.testing.assert_allclose(np.array(ahead), [0.5, 100 / (100 + net.distance_scale), 0.75], atol=1e-6)
    left = sensors.sensor_inputs(me, agent(0.0, 10.0, 0.0), net)
    assert float(left[0]) == pytest.approx(0.75, abs=1e-6)
    assert float(left[2]) == pytest.approx(0.5, abs=1e-6)
