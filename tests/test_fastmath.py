import jax.numpy as jnp
import numpy as np

from tt_jax.model import fastmath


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
