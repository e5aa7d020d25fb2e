import jax
import jax.numpy as jnp
import numpy as np
import pytest
import chex

from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import game, network

CONFIG = Config().replace(vehicle={"substeps": 20})


def genomes(n, seed=0, scale=1.0):
    return scale * network.random_genomes(jax.random.PRNGKey(seed), n, CONFIG.network)


def test_trace_shapes_and_start():
    g = genomes(2)
    trace = game.play(g[0], g[1], jax.random.PRNGKey(0), CONFIG, 50)
    assert trace.turn_a.shape == (50,) and trace.prediction_error_b.shape == (50,)
    assert trace.a.x.shape == (50,) and trace.b.theta.shape == (50,)
    # the first recorded position is one neural step from the start
    start_a = np.array(CONFIG.game.start_a)
    assert np.hypot(float(trace.a.x[0]) - start_a[0], float(trace.a.y[0]) - start_a[1]) < 11


def test_noise_free_games_ignore_the_key_and_noise_changes_them():
    g = genomes(2, seed=3)
    one = game.play(g[0], g[1], jax.random.PRNGKey(0), CONFIG, 100)
    two = game.play(g[0], g[1], jax.random.PRNGKey(1), CONFIG, 100)
    np.testing.assert_array_equal(np.array(one.a.x), np.array(two.a.x))
    noisy = game.play(g[0], g[1], jax.random.PRNGKey(1), CONFIG, 100, noise_amplitude=0.05)
    assert not np.allclose(np.array(one.a.x), np.array(noisy.a.x))


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_no_game_gives_both_agents_the_turn_and_all_stays_finite():
    g_a, g_b = genomes(64, seed=1, scale=3.0), genomes(64, seed=2, scale=3.0)
    keys = jax.random.split(jax.random.PRNGKey(5), 64)
    play = jax.vmap(lambda a, b, k: game.play(a, b, k, CONFIG, 300, noise_amplitude=0.05))
    trace = play(g_a, g_b, keys)
    assert int(trace.turn_a.sum()) > 0 and int(trace.turn_b.sum()) > 0
    assert not bool(jnp.any(trace.turn_a & trace.turn_b))
    chex.assert_tree_all_finite((trace.a, trace.b, trace.prediction_error_a, trace.prediction_error_b))


def test_extreme_weights_stay_finite():
    g = genomes(2, seed=7, scale=1e4)
    trace = game.play(g[0], g[1], jax.random.PRNGKey(0), CONFIG, 100, noise_amplitude=1.0)
    chex.assert_tree_all_finite(trace)
