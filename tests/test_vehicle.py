import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.turn_taking.config import VehicleParams
from tt_jax.turn_taking.model import vehicle

P = VehicleParams(integrator="rk4")  # the paper's method; the engine's default is the closed form


def run(state, f1, f2, steps, params=P):
    for _ in range(steps):
        state = vehicle.advance(state, f1, f2, params)
    return state


def test_equal_forces_from_rest_drive_straight_to_terminal_speed():
    f = 2.0
    state = run(vehicle.initial_state(0.0, 0.0, 0.3), f, f, steps=15)
    assert float(state.theta) == pytest.approx(0.3, abs=1e-6)
    assert float(state.omega) == pytest.approx(0.0, abs=1e-6)
    # magnitude (f1 + f2) / D1; with the paper's sign convention the agent moves against its heading
    assert abs(float(state.v)) == pytest.approx(2 * f / P.drag_linear, rel=1e-4)
    assert float(state.v) < 0
    dx, dy = float(state.x), float(state.y)
    # a straight line along the heading (started at the origin, where float32 positions are finest)
    assert np.arctan2(-dy, -dx) == pytest.approx(0.3, abs=1e-5)
    assert np.hypot(dx, dy) > 10


def test_opposite_forces_turn_on_the_spot():
    state = run(vehicle.initial_state(10.0, 20.0, 0.0), 1.5, -1.5, steps=3)
    assert float(state.x) == pytest.approx(10.0, abs=1e-5)
    assert float(state.y) == pytest.approx(20.0, abs=1e-5)
    assert float(state.v) == pytest.approx(0.0, abs=1e-6)
    expected_omega = -vehicle.torque(1.5, -1.5, P) / P.drag_angular
    assert float(state.omega) == pytest.approx(expected_omega, rel=1e-4)
    assert abs(float(state.theta)) > 0.5


def test_rk4_error_falls_sixteen_fold_when_dt_halves():
    with jax.enable_x64(True):
        start = vehicle.VehicleState(*(jnp.float64(v) for v in (0.0, 0.0, 0.2, 3.0, 0.8)))
        f1, f2 = jnp.float64(-4.0), jnp.float64(1.0)

        def integrate(dt, n):
            state = start
            for _ in range(n):
                state = vehicle.rk4_step(state, f1, f2, P, dt)
            return np.array(state)

        reference = integrate(1 / 256, 256)
        coarse = np.abs(integrate(1 / 8, 8) - reference).max()
        fine = np.abs(integrate(1 / 16, 16) - reference).max()
    assert 12 < coarse / fine < 20


def test_advance_is_substeps_of_rk4():
    params = VehicleParams(substeps=7, dt=0.02, integrator="rk4")
    state = vehicle.VehicleState(*(jnp.float32(v) for v in (1.0, 2.0, 0.5, 1.0, -0.3)))
    stepped = state
    for _ in range(7):
        stepped = vehicle.rk4_step(stepped, 1.0, 0.5, params, 0.02)
    advanced = vehicle.advance(state, 1.0, 0.5, params)
    np.testing.assert_allclose(np.array(advanced), np.array(stepped), rtol=1e-6)


def test_max_step_distance_is_reachable_but_not_exceeded():
    params = P
    state = run(vehicle.initial_state(0.0, 0.0, 0.0), -params.force_max, -params.force_max, steps=20)
    before = (float(state.x), float(state.y))
    state = vehicle.advance(state, -params.force_max, -params.force_max, params)
    moved = np.hypot(float(state.x) - before[0], float(state.y) - before[1])
    assert moved == pytest.approx(vehicle.max_step_distance(params), rel=1e-3)


def test_exact_integrator_agrees_with_rk4_over_the_reachable_range():
    """Over one neural step, across forces of +-force_max, speeds up to the terminal speed and turn rates up to
    the top rate, the closed form agrees with the paper's RK4 to better than 1e-5 relative."""
    exact = VehicleParams(integrator="exact")
    n = 20_000
    with jax.enable_x64(True):
        k = jax.random.split(jax.random.PRNGKey(0), 5)
        u = lambda key, lim: jax.random.uniform(key, (n,), jnp.float64, -lim, lim)
        v_top = 2 * P.force_max / P.drag_linear
        w_top = 2 * P.radius * P.force_max / P.drag_angular
        start = vehicle.VehicleState(jnp.zeros(n), jnp.zeros(n), u(k[0], np.pi), u(k[1], v_top), u(k[2], w_top))
        f1, f2 = u(k[3], P.force_max), u(k[4], P.force_max)
        rk4 = jax.jit(lambda s, a, b: vehicle.advance(s, a, b, P))(start, f1, f2)
        closed = jax.jit(lambda s, a, b: vehicle.advance(s, a, b, exact))(start, f1, f2)
        displacement = np.hypot(np.array(rk4.x), np.array(rk4.y))
        error = np.hypot(np.array(closed.x - rk4.x), np.array(closed.y - rk4.y))
        assert displacement.max() > 5  # the sample reaches fast motion
        assert np.max(error / np.maximum(displacement, 1e-3)) < 1e-5
        for field in ("theta", "v", "omega"):
            a, b = np.array(getattr(closed, field)), np.array(getattr(rk4, field))
            assert np.max(np.abs(a - b) / np.maximum(np.abs(b), 1.0)) < 1e-5, field
