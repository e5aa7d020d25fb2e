"""The two-wheeled vehicle of paper eqs. (1)-(2), integrated with fourth-order Runge-Kutta.

    M v'      + D1 v      + f1 + f2     = 0        (1)
    I theta'' + D2 theta' + tau(f1, f2) = 0        (2)   with tau = R (f1 - f2)
    x' = v cos(theta),  y' = v sin(theta)

The signs are the paper's: with this convention a positive total force pushes the agent backwards along its
heading, and the terminal speed is -(f1 + f2) / D1. The motor map f = force_max (2 z - 1) is symmetric, so the
sign is only a relabelling that evolution absorbs. Forces are held constant over one neural step of
`substeps` Runge-Kutta steps of size dt (the paper: 100 steps of 0.01).
"""

from __future__ import annotations

from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.turn_taking.config import VehicleParams
from tt_jax.turn_taking.model import fastmath


class VehicleState(NamedTuple):
    x: jax.Array
    y: jax.Array
    theta: jax.Array  # heading
    v: jax.Array  # speed along the heading
    omega: jax.Array  # theta'


def torque(f1, f2, params: VehicleParams):
    """tau(f1, f2): the two motors sit diametrically opposite, each at the body radius R from the centre."""
    return params.radius * (f1 - f2)


def derivative(state: VehicleState, f1, f2, params: VehicleParams, sin_cos=None) -> VehicleState:
    """The right-hand side of eqs. (1)-(2) as a first-order system. `sin_cos` may pass in (sin theta, cos theta)."""
    sin_theta, cos_theta = fastmath.sincos(state.theta) if sin_cos is None else sin_cos
    return VehicleState(
        x=state.v * cos_theta,
        y=state.v * sin_theta,
        theta=state.omega,
        v=-(params.drag_linear * state.v + f1 + f2) / params.mass,  # eq. (1)
        omega=-(params.drag_angular * state.omega + torque(f1, f2, params)) / params.inertia,  # eq. (2)
    )


def rk4_step(state: VehicleState, f1, f2, params: VehicleParams, dt) -> VehicleState:
    """One classical Runge-Kutta step of size dt (Delta T_1).

    The stage headings theta + h k_theta differ from theta by at most dt times the top turn rate (0.01 rad
    at the defaults), so their sin and cos come from those of theta by angle addition: the same RK4, with one
    sin/cos evaluation per step instead of four (the cost that dominates on XLA:CPU).
    """
    sin_cos = fastmath.sincos(state.theta)

    def stage(k, h):
        shifted = VehicleState(*(s + h * d for s, d in zip(state, k)))
        return derivative(shifted, f1, f2, params, fastmath.rotate(sin_cos, h * k.theta))

    k1 = derivative(state, f1, f2, params, sin_cos)
    k2 = stage(k1, dt / 2)
    k3 = stage(k2, dt / 2)
    k4 = stage(k3, dt)
    return VehicleState(*(s + dt / 6 * (a + 2 * b + 2 * c + d) for s, a, b, c, d in zip(state, k1, k2, k3, k4)))


def advance(state: VehicleState, f1, f2, params: VehicleParams) -> VehicleState:
    """The state one neural step (Delta T_2 = substeps * dt) later, forces held constant.

    `integrator = "rk4"` is the paper's method: `substeps` classical Runge-Kutta steps, in a loop unrolled
    `unroll` times (fully unrolling 100 steps makes XLA's compile time explode, and 50 was 80x slower than 10
    on XLA:CPU). `"exact"` uses the closed form below.
    """
    if params.integrator == "exact":
        state = exact_advance(state, f1, f2, params)
    else:
        state = jax.lax.fori_loop(0, params.substeps, lambda _, s: rk4_step(s, f1, f2, params, params.dt), state,
                                  unroll=params.unroll)
    # theta is kept in [-pi, pi): an unbounded float32 heading loses the precision that 0.01-sized steps need
    return state._replace(theta=fastmath.wrap(state.theta))


def exact_advance(state: VehicleState, f1, f2, params: VehicleParams) -> VehicleState:
    """Eqs. (1)-(2) solved in closed form over one neural step of length T = substeps * dt.

    With the forces constant, v and omega relax exponentially to their terminal values and theta integrates
    omega exactly:
        v(t)     = v_inf + (v0 - v_inf) e^(-t/tau_v),        v_inf = -(f1 + f2) / D1,   tau_v = M / D1
        omega(t) = w_inf + (w0 - w_inf) e^(-t/tau_w),        w_inf = -tau(f1, f2) / D2, tau_w = I / D2
        theta(t) = theta0 + w_inf t + (w0 - w_inf) tau_w (1 - e^(-t/tau_w))
    Only x(T) = x0 + int_0^T v cos(theta) dt and y(T) need a quadrature: Gauss-Legendre with `exact_nodes`
    nodes on each of `exact_intervals` equal sub-intervals.
    """
    T = params.substeps * params.dt
    tau_v = params.mass / params.drag_linear
    tau_w = params.inertia / params.drag_angular
    v_inf = -(f1 + f2) / params.drag_linear
    w_inf = -torque(f1, f2, params) / params.drag_angular

    def speed(v0, v_inf, t):  # t is a Python number: the exponentials are constants
        return v_inf + (v0 - v_inf) * float(np.exp(-t / tau_v))

    def heading(theta0, w0, w_inf, t):
        return theta0 + w_inf * t - (w0 - w_inf) * float(tau_w * np.expm1(-t / tau_w))

    # Gauss-Legendre nodes and weights of the whole step, summed node by node in a fixed order (elementwise
    # work for any batch shape, and the same rounding whatever the batch)
    nodes, weights = np.polynomial.legendre.leggauss(params.exact_nodes)
    h = T / params.exact_intervals
    dx = dy = 0.0  # the displacement, accumulated apart from the (large) position to keep its precision
    for i in range(params.exact_intervals):
        for node, weight in zip(nodes, weights):
            t = (i + (node + 1) / 2) * h
            sin_t, cos_t = fastmath.sincos(heading(state.theta, state.omega, w_inf, t))
            v_t = speed(state.v, v_inf, t)
            dx, dy = dx + (weight * h / 2) * v_t * cos_t, dy + (weight * h / 2) * v_t * sin_t
    return VehicleState(
        x=state.x + dx,
        y=state.y + dy,
        theta=heading(state.theta, state.omega, w_inf, T),
        v=speed(state.v, v_inf, T),
        omega=w_inf + (state.omega - w_inf) * float(np.exp(-T / tau_w)),
    )


def initial_state(x, y, theta) -> VehicleState:
    """At rest at (x, y), facing theta."""
    x = jnp.asarray(x, jnp.result_type(float))
    zero = jnp.zeros_like(x)
    return VehicleState(x=x, y=jnp.asarray(y, x.dtype), theta=jnp.asarray(theta, x.dtype), v=zero, omega=zero)


def max_step_distance(params: VehicleParams) -> float:
    """The farthest an agent can move in one neural step: terminal speed 2 force_max / D1 times Delta T_2."""
    return 2 * params.force_max / params.drag_linear * params.dt * params.substeps
