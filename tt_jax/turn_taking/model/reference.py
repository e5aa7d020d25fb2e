"""A plain NumPy implementation of the game, written for clarity rather than speed.

It is the engine's correctness oracle (tests compare trajectories, turn flags and prediction errors with the
JAX engine for the same genomes and noise) and the baseline of the benchmarks. It shares nothing with the JAX
code but the config and the genome layout: textbook RK4 with four sin/cos evaluations per step, the network as
matrix products, all in float64, vectorised over games.
"""

from __future__ import annotations

import numpy as np

from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import network


def _weights(genomes: np.ndarray, config: Config) -> dict[str, np.ndarray]:
    parts, start = {}, 0
    for name, shape in network.shapes(config.network).items():
        size = int(np.prod(shape))
        parts[name] = genomes[:, start : start + size].reshape(len(genomes), *shape)
        start += size
    return parts


def _sigmoid(x):
    return 1.0 / (1.0 + np.exp(-x))


def _wrap(angle):
    return (angle + np.pi) % (2 * np.pi) - np.pi


def _derivative(s, f1, f2, v):
    x, y, theta, speed, omega = s
    return np.stack([
        speed * np.cos(theta),
        speed * np.sin(theta),
        omega,
        -(v.drag_linear * speed + f1 + f2) / v.mass,
        -(v.drag_angular * omega + v.radius * (f1 - f2)) / v.inertia,
    ])


def advance(state: np.ndarray, f1, f2, config: Config) -> np.ndarray:
    """state [5, N] (x, y, theta, v, omega) one neural step later: `substeps` classical RK4 steps."""
    v, dt = config.vehicle, config.vehicle.dt
    for _ in range(v.substeps):
        k1 = _derivative(state, f1, f2, v)
        k2 = _derivative(state + dt / 2 * k1, f1, f2, v)
        k3 = _derivative(state + dt / 2 * k2, f1, f2, v)
        k4 = _derivative(state + dt * k3, f1, f2, v)
        state = state + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    state[2] = _wrap(state[2])
    return state


def _inputs(me, other, config: Config):
    dx, dy = other[0] - me[0], other[1] - me[1]
    d = np.hypot(dx, dy)
    bearing = _wrap(np.arctan2(dy, dx) - me[2])
    return np.stack([0.5 + bearing / (2 * np.pi), d / (d + config.network.distance_scale),
                     0.5 + _wrap(other[2] - me[2]) / (2 * np.pi)], axis=-1)


def _has_turn(me, other, config: Config):
    g = config.game
    back = np.abs(_wrap(np.arctan2(me[1] - other[1], me[0] - other[0]) - other[2])) >= np.pi - g.rear_scope_phi
    near = np.hypot(me[0] - other[0], me[1] - other[1]) <= g.rear_scope_r
    facing = np.abs(_wrap(np.arctan2(other[1] - me[1], other[0] - me[0]) - me[2])) < np.pi / 2
    return back & near & (facing if g.require_facing else True)


def _net(w, y, c, config: Config):
    h = _sigmoid(np.einsum("ni,nij->nj", y, w["w"]) + np.einsum("nl,nlj->nj", c, w["w_context"]) + w["b1"])
    z = _sigmoid(np.einsum("nj,njk->nk", h, w["u"]) + w["b2"])
    c = _sigmoid(np.einsum("nj,njl->nl", h, w["u_context"]) + w["b3"])
    force = config.vehicle.force_max * (2 * z[:, :2] - 1)
    return force[:, 0], force[:, 1], z[:, 2:], c


def play(genomes_a: np.ndarray, genomes_b: np.ndarray, noise: np.ndarray, config: Config) -> dict[str, np.ndarray]:
    """N games at once: genomes [N, D], noise [N, T, 2, 3]. Returns per-step arrays [N, T]."""
    n, steps = noise.shape[:2]
    g = config.game
    wa, wb = _weights(np.asarray(genomes_a, np.float64), config), _weights(np.asarray(genomes_b, np.float64), config)
    a = np.tile(np.array([*g.start_a, g.heading_a, 0.0, 0.0])[:, None], (1, n))
    b = np.tile(np.array([*g.start_b, g.heading_b, 0.0, 0.0])[:, None], (1, n))
    ca = cb = np.full((n, config.network.context), config.network.context_init)
    out = {k: np.zeros((n, steps)) for k in ("turn_a", "turn_b", "prediction_error_a", "prediction_error_b",
                                             "xa", "ya", "xb", "yb")}
    ya, yb = _inputs(a, b, config), _inputs(b, a, config)
    for t in range(steps):
        f1a, f2a, pa, ca = _net(wa, ya + noise[:, t, 0], ca, config)
        f1b, f2b, pb, cb = _net(wb, yb + noise[:, t, 1], cb, config)
        a, b = advance(a, f1a, f2a, config), advance(b, f1b, f2b, config)
        ya, yb = _inputs(a, b, config), _inputs(b, a, config)
        out["turn_a"][:, t], out["turn_b"][:, t] = _has_turn(a, b, config), _has_turn(b, a, config)
        out["prediction_error_a"][:, t] = np.sum((pa - ya) ** 2, axis=1)
        out["prediction_error_b"][:, t] = np.sum((pb - yb) ** 2, axis=1)
        out["xa"][:, t], out["ya"][:, t], out["xb"][:, t], out["yb"][:, t] = a[0], a[1], b[0], b[1]
    return out
