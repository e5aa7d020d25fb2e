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

from tt_jax.config import VehicleParams


class VehicleState(NamedTuple):
    x: jax.Array
    y: jax.Array
    theta: jax.Array  # heading
    v: jax.Array  # speed along the heading
    omega: jax.Array  # theta'


def torque(f1, f2, params: VehicleParams):
    """tau(f1, f2): the two motors sit diametrically opposite, each at the body radius R from the centre."""
    return params.radius * (f1 - f2)


def derivative(state: VehicleState, f1, f2, params: VehicleParams) -> VehicleState:
    """The right-hand side of eqs. (1)-(2) as a first-order system."""
    return VehicleState(
        x=state.v * jnp.cos(state.theta),
        y=state.v * jnp.sin(state.theta),
        theta=state.omega,
        v=-(params.drag_linear * state.v + f1 + f2) / params.mass,  # eq. (1)
        omega=-(params.drag_angular * state.omega + torque(f1, f2, params)) / params.inertia,  # eq. (2)
    )


def rk4_step(state: VehicleState, f1, f2, params: VehicleParams, dt) -> VehicleState:
    """One classical Runge-Kutta step of size dt (Delta T_1)."""

    def shifted(k, h):
        return VehicleState(*(s + h * d for s, d in zip(state, k)))

    k1 = derivative(state, f1, f2, params)
    k2 = derivative(shifted(k1, dt / 2), f1, f2, params)
    k3 = derivative(shifted(k2, dt / 2), f1, f2, params)
    k4 = derivative(shifted(k3, dt), f1, f2, params)
    return VehicleState(*(s + dt / 6 * (a + 2 * b + 2 * c + d) for s, a, b, c, d in zip(state, k1, k2, k3, k4)))


def advance(state: VehicleState, f1, f2, params: VehicleParams) -> VehicleState:
    """The state one neural step (Delta T_2 = substeps * dt) later, forces held constant.

    The sub-steps run as a rolled loop: unrolling 100 Runge-Kutta steps makes XLA's compile time explode.
    """
    return jax.lax.fori_loop(0, params.substeps, lambda _, s: rk4_step(s, f1, f2, params, params.dt), state)


def initial_state(x, y, theta) -> VehicleState:
    """At rest at (x, y), facing theta."""
    x = jnp.asarray(x, jnp.result_type(float))
    zero = jnp.zeros_like(x)
    return VehicleState(x=x, y=jnp.asarray(y, x.dtype), theta=jnp.asarray(theta, x.dtype), v=zero, omega=zero)


def max_step_distance(params: VehicleParams) -> float:
    """The farthest an agent can move in one neural step: terminal speed 2 force_max / D1 times Delta T_2."""
    return 2 * params.force_max / params.drag_linear * params.dt * params.substeps
