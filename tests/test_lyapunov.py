"""Conditional Lyapunov exponents lambda_{A|B}, lambda_{B|A} (each agent against the other's recorded trail):
known answers of time-dependent maps, the conditioning against the coupled game, and classify's report."""

import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.cli import analysis as cli
from tt_jax.run.archive import open_run
from tt_jax.turn_taking.analysis import lyapunov
from tt_jax.turn_taking.model import game, network

from conftest import assert_refused, tiny_config

KEY = jax.random.PRNGKey(0)
CONFIG = tiny_config()  # the fixture's config: the real-pair tests and classify's share one compiled program
FIXTURE = Path(__file__).parent / "fixtures" / "archive_two_populations"


def recorded_input(steps, seed=1):
    """A recorded driving signal u_t [steps], a fixed input with no tangent of its own."""
    return jax.random.uniform(jax.random.PRNGKey(seed), (steps,), minval=-1.0, maxval=1.0)


# --- known answers -----------------------------------------------------------------------------------------

def test_a_contracting_follower_has_exponent_log_a():
    """x' = a R(phi) x + f(u_t): every tangent vector shrinks by exactly a per step, whatever u drives."""
    a, phi = 0.6, 0.3
    c, s = np.cos(phi), np.sin(phi)
    follow = lambda x, u: (a * (c * x[0] - s * x[1]) + jnp.sin(3 * u), a * (s * x[0] + c * x[1]) + u ** 2)
    u = recorded_input(600)
    lam, logs = lyapunov.largest_lyapunov(follow, (jnp.float32(0.2), jnp.float32(-0.1)), 500, KEY, transient=100,
                                          xs=u)
    assert logs.shape == (500,)
    assert abs(float(lam) - np.log(a)) < 1e-5
    np.testing.assert_allclose(logs, np.log(a), atol=1e-5)
    assert abs(float(lyapunov.finite_time(logs, 340, 500)) - np.log(a)) < 1e-5


def test_a_driven_doubling_map_has_exponent_log_2():
    """x' = 2 x + u_t mod 1: slope 2 everywhere, lambda = log 2 exactly (chaotic), for any recorded u."""
    lam, _ = lyapunov.largest_lyapunov(lambda x, u: jnp.mod(2 * x + u, 1.0), jnp.float32(0.3), 1000, KEY,
                                       transient=50, xs=recorded_input(1050))
    assert abs(float(lam) - np.log(2)) < 1e-5


def test_a_driven_expanding_map_has_the_mean_log_slope_of_its_recording_step_by_step():
    """x' = m_t x + u_t mod 1 with a recorded slope m_t in (1, 3): lambda = mean log m_t, and each step's log
    growth is that step's log m_t, so the inputs line up with the steps, after a transient and in a window."""
    steps, transient = 800, 40
    m = 2 + recorded_input(transient + steps, seed=2)
    u = recorded_input(transient + steps, seed=3)
    expand = lambda x, xs: jnp.mod(xs[0] * x + xs[1], 1.0)
    lam, logs = lyapunov.largest_lyapunov(expand, jnp.float32(0.3), steps, KEY, transient, xs=(m, u))
    exact = np.log(np.asarray(m, np.float64))
    np.testing.assert_allclose(logs, exact[transient:], atol=1e-5)
    assert abs(float(lam) - exact[transient:].mean()) < 1e-5
    _, from_zero = lyapunov.largest_lyapunov(expand, jnp.float32(0.3), transient + steps, KEY, xs=(m, u))
    assert abs(float(lyapunov.finite_time(from_zero, 340, 800)) - exact[340:800].mean()) < 1e-5


def test_without_inputs_the_map_is_as_before():
    """The old signature: a map of the state alone; the same as the time-dependent map that ignores its input."""
    logistic = lambda x: 4 * x * (1 - x)
    lam, logs = lyapunov.largest_lyapunov(logistic, jnp.float32(0.3), 300, KEY, transient=20)
    lam_xs, logs_xs = lyapunov.largest_lyapunov(lambda x, _: logistic(x), jnp.float32(0.3), 300, KEY, transient=20,
                                                xs=jnp.zeros(320))
    np.testing.assert_array_equal(logs, logs_xs)
    assert float(lam) == float(lam_xs)


# --- the conditioning on the real game ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def pair():
    g = network.random_genomes(jax.random.PRNGKey(5), 2, CONFIG.network)
    return g[0], g[1]


def test_against_its_partners_own_trail_each_agent_replays_the_coupled_game_exactly(pair):
    """F_A driven by B's recorded trail from the same game gives A's coupled trajectory bit for bit (and F_B
    B's): the conditional exponent follows the coupled orbit and only the tangent dynamics differ."""
    steps = 60
    trace = game.rollout(*pair, jnp.zeros((steps, 2, 3)), CONFIG, record=True)
    start = game.initial_game_state(CONFIG)
    for i, (me, partner) in enumerate(((trace.a, trace.b), (trace.b, trace.a))):
        step = lyapunov.conditional_step(network.unflatten(pair[i], CONFIG.network), i, CONFIG)
        _, own = jax.lax.scan(lambda s, p: (step(s, p),) * 2, lyapunov.own_state(start, i), partner)
        for field in me._fields:
            np.testing.assert_array_equal(np.asarray(getattr(own.vehicle, field)), np.asarray(getattr(me, field)))
        # and what the agent sensed: y of the coupled game after every step
        np.testing.assert_array_equal(np.asarray(own.inputs), np.asarray(trace.inputs_a if i == 0 else trace.inputs_b))


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_conditional_exponents_of_a_real_pair_are_finite_and_the_full_window_is_the_whole_orbit(pair):
    steps = 80
    a, b = (jnp.stack([x, y]) for x, y in ((pair[0], pair[1]), (pair[1], pair[0])))
    whole = lyapunov.pair_exponents(a, b, CONFIG, steps, transient=0, window=(0, steps))
    for name in ("lyapunov", "lambda_a_given_b", "lambda_b_given_a"):
        assert whole[name].shape == (2,) and np.all(np.isfinite(whole[name]))
        np.testing.assert_allclose(whole[f"{name}_ft"], whole[name], rtol=1e-6, atol=1e-7)
    # after a transient the coupled one is game_lyapunov's, the same tangent dynamics from the same vector
    later = lyapunov.pair_exponents(a, b, CONFIG, steps=50, transient=30, window=(40, 80))
    np.testing.assert_allclose(later["lyapunov"], lyapunov.game_lyapunov(a, b, CONFIG, 50, 30), atol=1e-6)
    assert later["lambda_a_given_b"].shape == (2,) and later["lambda_b_given_a_ft"].shape == (2,)
    with pytest.raises(ValueError):
        lyapunov.pair_exponents(a, b, CONFIG, 50, 30, window=(40, 81))


# --- classify's report -------------------------------------------------------------------------------------

@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_classify_reports_the_conditional_exponents(tmp_path, capsys):
    args = [str(FIXTURE), "--out", str(tmp_path), "--steps", "75", "--generations", "0,5", "--transient", "5"]
    assert cli.main("classify", [*args, "--finite-time", "20-75"]) == 0
    numbers = json.loads((tmp_path / "classify.json").read_text())
    assert numbers["finite_time"] == [20, 75]
    for p in numbers["pairs"]:
        for key in ("lambda_a_given_b", "lambda_b_given_a", "lambda_a_given_b_ft", "lambda_b_given_a_ft"):
            assert np.isfinite(p[key]), key
    assert "A|B" in capsys.readouterr().out
    # the default window, 340-1000, is longer than this game: left out, and the line says so
    assert cli.main("classify", args) == 0
    numbers = json.loads((tmp_path / "classify.json").read_text())
    assert numbers["finite_time"] is None and numbers["pairs"][0]["lambda_a_given_b_ft"] is None
    assert np.isfinite(numbers["pairs"][0]["lambda_a_given_b"])
    assert "no finite-time window" in capsys.readouterr().out
    run = open_run(FIXTURE)
    for window, words in (("20-76", "does not fit"), ("60-20", "A < B"), ("x", "A-B")):
        assert_refused(lambda a: cli.main("classify", a), [*args, "--finite-time", window], words, capsys,
                       tmp_path, run.path)
