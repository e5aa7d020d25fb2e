"""The counter-based sensor noise: its statistics, its resolution, and that it depends on nothing but its counter."""

import jax
import numpy as np
import pytest

from tt_jax.turn_taking.model import game, noise

N = 1_000_000


def draws(key=0, steps=N // 6 + 1):
    """At least 10^6 numbers of one game: [steps, 2 agents, 3 inputs], in (-1, 1)."""
    return np.asarray(noise.sensor_noise(jax.random.PRNGKey(key), steps, 2, 3, 1.0), np.float64)


def lowbias32_python(x: int) -> int:
    """The published mixer in plain integers, as the reference for the jnp version's wrap-around arithmetic."""
    x ^= x >> 16
    x = (x * 0x7FEB352D) & 0xFFFFFFFF
    x ^= x >> 15
    x = (x * 0x846CA68B) & 0xFFFFFFFF
    return x ^ (x >> 16)


def test_mixer_is_lowbias32():
    xs = [0, 1, 2, 0x9E3779B9, 0xFFFFFFFF, 123456789]
    ours = np.asarray(noise.lowbias32(np.array(xs, np.uint32)))
    assert ours.tolist() == [lowbias32_python(x) for x in xs]


def test_mean_variance_and_range():
    x = draws().ravel()[:N]
    assert x.size == N and -1 < x.min() and x.max() < 1
    # 5 standard errors: sd of the mean sqrt(1/3 / N) = 5.8e-4; of the variance sqrt((1/5 - 1/9) / N) = 3.0e-4
    assert abs(x.mean()) < 5 * 5.8e-4
    assert abs(x.var() - 1 / 3) < 5 * 3.0e-4


def test_kolmogorov_smirnov_against_uniform():
    x = np.sort(draws(key=1).ravel()[:N])
    cdf = (x + 1) / 2
    i = np.arange(1, N + 1)
    d = max(np.max(i / N - cdf), np.max(cdf - (i - 1) / N))
    assert d < 1.95 / np.sqrt(N)  # the 0.1 % critical value of the Kolmogorov distribution


def test_24_bit_resolution_symmetric_about_zero():
    x = draws(key=2, steps=10_000).ravel()
    scaled = x * 2**24
    assert np.all(scaled == np.round(scaled)) and np.all(np.round(scaled) % 2 == 1)  # odd multiples of 2^-24
    assert len(np.unique(x)) > 0.99 * x.size  # 60,000 draws from 2^24 values: almost all distinct


@pytest.mark.parametrize("axis", ["step", "agent", "input", "game"])
def test_neighbouring_counters_are_uncorrelated(axis):
    x = draws(key=3)
    if axis == "step":
        a, b = x[:-1], x[1:]
    elif axis == "agent":
        a, b = x[:, 0], x[:, 1]
    elif axis == "input":
        a, b = x[:, :, :-1], x[:, :, 1:]
    else:  # games whose keys are neighbours in the generation's split, as evaluate.game_keys makes them
        keys = jax.random.split(jax.random.PRNGKey(4), 2)
        a, b = (np.asarray(noise.sensor_noise(k, N // 6, 2, 3, 1.0)) for k in keys)
    r = np.corrcoef(np.ravel(a), np.ravel(b))[0, 1]
    assert abs(r) < 5e-3  # 1/sqrt(n) is at most 1.4e-3 for these n


def test_a_step_of_a_batch_equals_the_same_step_of_each_game_alone():
    keys = jax.random.split(jax.random.PRNGKey(5), 7)
    alone = np.stack([np.asarray(game.sensor_noise(k, 40, 0.1)) for k in keys], axis=-1)  # [40, 2, 3, 7]
    for t in (0, 1, 39):
        np.testing.assert_array_equal(np.asarray(noise.at_step(keys, t, 2, 3, 0.1)), alone[t])


def test_typed_and_raw_keys_give_the_same_numbers():
    raw = jax.random.PRNGKey(6)
    typed = jax.random.wrap_key_data(raw)
    np.testing.assert_array_equal(np.asarray(noise.sensor_noise(raw, 5, 2, 3, 1.0)),
                                  np.asarray(noise.sensor_noise(typed, 5, 2, 3, 1.0)))
