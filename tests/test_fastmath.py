import jax.numpy as jnp
import numpy as np

from tt_jax.turn_taking.model import fastmath


def test_sincos_matches_numpy_to_float32_accuracy():
    x = np.concatenate([np.linspace(-8000, 8000, 400_001), np.linspace(-4, 4, 100_001)]).astype(np.float32)
    s, c = fastmath.sincos(jnp.asarray(x))
    exact = x.astype(np.float64)
    assert np.max(np.abs(np.array(s) - np.sin(exact))) < 2e-7
    assert np.max(np.abs(np.array(c) - np.cos(exact))) < 2e-7


def test_rotation_by_small_angles():
    theta = np.linspace(-np.pi, np.pi, 1001)
    for d in (1e-4, 0.01, -0.1, 0.5):
        s, c = fastmath.rotate((jnp.sin(theta), jnp.cos(theta)), d)
        assert np.max(np.abs(np.array(s) - np.sin(theta + d))) < 3e-7
        assert np.max(np.abs(np.array(c) - np.cos(theta + d))) < 3e-7


def test_atan2_matches_numpy_to_its_stated_bound_in_every_octant():
    rng = np.random.default_rng(0)
    n = 1_000_000
    scale = rng.choice(np.float32([1e-3, 1.0, 1e3]), n)  # the ratio matters, not the size
    y, x = (rng.normal(size=n).astype(np.float32) * scale for _ in range(2))
    edges = np.float32([0, 1, -1, 1, 0, -1, 0, 1e-30])  # axes, diagonals, tiny values
    y, x = np.concatenate([y, edges]), np.concatenate([x, edges[::-1]])
    ours = np.asarray(fastmath.atan2(jnp.asarray(y), jnp.asarray(x)))
    assert np.max(np.abs(ours - np.arctan2(y.astype(np.float64), x.astype(np.float64)))) < 5e-7
    assert float(fastmath.atan2(jnp.float32(0), jnp.float32(0))) == 0.0


def test_wrap_maps_into_minus_pi_to_pi_without_moving_the_angle():
    a = np.concatenate([np.linspace(-60, 60, 200_001), [np.pi, -np.pi, 3 * np.pi]]).astype(np.float32)
    w = np.asarray(fastmath.wrap(jnp.asarray(a)), np.float64)
    assert np.all(np.abs(w) <= np.pi + 1e-6)
    turns = (a - w) / (2 * np.pi)  # a whole number of turns removed
    assert np.max(np.abs(turns - np.round(turns))) < 1e-6
