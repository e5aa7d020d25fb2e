"""The three-attractor measure of the addendum (tt_jax.turn_taking.analysis.attractors): the classes of a stretch of
game on
constructed numbers and trails, the start grid, and the measure's games against the engine's own."""

import json
import math

import jax
import numpy as np
import pytest

from tt_jax.turn_taking.analysis import attractors as at

P = dict(turn_taking_switches=6, chase_turn_time=0.5, chase_share=0.9, chase_max_switches=1, mutual_turn_time=0.1,
         circle_revolutions=1)


def numbers(turn_a, turn_b, switches, rev_a=0.0, rev_b=0.0, steps=1000):
    return dict(turn_a=np.asarray([turn_a]), turn_b=np.asarray([turn_b]), switches=np.asarray([switches]),
                revolutions_a=np.asarray([rev_a]), revolutions_b=np.asarray([rev_b]), steps=steps)


@pytest.mark.parametrize("n, want", [
    (numbers(950, 0, 0), at.A_CHASES),
    (numbers(0, 600, 1), at.B_CHASES),
    (numbers(940, 60, 1), at.A_CHASES),          # 94 % of the turn time, one switch
    (numbers(700, 250, 1), at.OTHER),            # 74 %: not a chase
    (numbers(400, 0, 0), at.OTHER),              # in the scope under half the steps: a chase that keeps slipping
    (numbers(950, 10, 2), at.OTHER),             # two switches
    (numbers(300, 300, 6), at.TURN_TAKING),
    (numbers(150, 150, 3, steps=500), at.TURN_TAKING),   # the rate: 6 per 1,000 steps
    (numbers(150, 150, 3, steps=1000), at.OTHER),
    (numbers(0, 0, 0, 5.0, -5.0), at.MUTUAL),    # both round one centre, either way round
    (numbers(50, 40, 0, 3.0, 3.0), at.MUTUAL),   # the turn held in 9 % of the steps
    (numbers(0, 0, 0, 5.0, 0.4), at.OTHER),      # only one of them circles
    (numbers(150, 0, 0, 3.0, 3.0), at.OTHER),    # 15 %: neither a chase nor mutual
])
def test_classes(n, want):
    assert at.classify(n, P)[0] == want


def test_mutual_chase_means_one_centre_not_two_spinners():
    """Two agents that each spin on the spot far apart turn hundreds of times but do not go round their common
    centre; two agents on one circle do."""
    t = np.arange(2000.0)
    spin = dict(xa=0 + 5 * np.cos(t), ya=5 * np.sin(t), xb=600 + 5 * np.cos(t), yb=5 * np.sin(t))
    phase = 2 * np.pi * t / 125
    circle = dict(
        xa=100 * np.cos(phase), ya=100 * np.sin(phase), xb=100 * np.cos(phase + 2), yb=100 * np.sin(phase + 2)
    )
    for trail, want in ((spin, at.OTHER), (circle, at.MUTUAL)):
        r = at.Record(turn_a=np.zeros((2000, 1), bool), turn_b=np.zeros((2000, 1), bool),
                      switched=np.zeros((2000, 1), bool), ha=np.zeros((2000, 1)), hb=np.zeros((2000, 1)),
                      **{k: v[:, None] for k, v in trail.items()})
        n = at.window_numbers(r, 0, 2000)
        assert at.classify(n, P)[0] == want
    assert abs(n["revolutions_a"][0] - 16) < 0.1  # 2000 steps of a 125-step circle


def test_the_start_grid_holds_every_combination_and_the_evolutions_start():
    from tt_jax.turn_taking.config import Config

    config = Config()
    grid = at.start_grid(config, [0, math.pi / 2], [50, 100])
    assert grid.shape == (6, 8)
    g = config.game
    evolution = np.asarray([*g.start_a, g.heading_a, *g.start_b, g.heading_b], np.float32)
    assert any(np.allclose(grid[:, k], evolution) for k in range(8))
    assert np.all(grid[0] == g.start_a[0]) and np.all(grid[4] == g.start_a[1])  # B to A's right
    assert sorted(set(np.round(grid[3] - grid[0]).tolist())) == [50, 100]


@pytest.mark.slow
def test_the_measures_games_are_the_engines_games():
    """From the evolution's start, `play_from`'s turn flags and trails equal `game.play`'s, noise-free and with
    noise keyed as the replays key it, batched or one by one."""
    from conftest import tiny_config
    from tt_jax.turn_taking.batch import replay
    from tt_jax.turn_taking.model import network

    config = tiny_config()
    a = np.asarray(network.random_genomes(jax.random.PRNGKey(0), 3, config.network))
    b = np.asarray(network.random_genomes(jax.random.PRNGKey(1), 3, config.network))
    g = config.game
    start = np.tile(np.asarray([[*g.start_a, g.heading_a, *g.start_b, g.heading_b]], np.float32).T, 3)
    keys = np.asarray(jax.random.split(jax.random.PRNGKey(5), 3))
    for amplitude in (0.0, 0.1):
        r = at.play_from(a, b, start, keys, config, 60, amplitude, batch=2)
        trace = replay.play_pairs(a, b, keys, np.full(3, amplitude, np.float32), config, 60)
        np.testing.assert_array_equal(r.turn_a, np.asarray(trace.turn_a).T)
        np.testing.assert_array_equal(r.turn_b, np.asarray(trace.turn_b).T)
        np.testing.assert_allclose(r.xa, np.asarray(trace.a.x).T, atol=1e-3)
        np.testing.assert_allclose(r.yb, np.asarray(trace.b.y).T, atol=1e-3)


@pytest.mark.slow
def test_a_seed_is_measured_and_counted(tmp_path):
    """The whole measure on a tiny archive's base pairs: one row per pair, 'classes' one letter per start, every
    count in range; the row's counts follow from the rows."""
    from conftest import tiny_config
    from tt_jax.run.archive import open_run
    from tt_jax.run.evolve import evolve

    config = tiny_config(generations=3)
    evolve(tmp_path / "run", config=config, seed=0)
    run = open_run(tmp_path / "run")
    measure = dict(P, headings=[0.0, math.pi], distances=[50.0, 100.0], steps=80, transient=40, orbit_games=2,
                   orbit_tolerance=2.0, orbit_max_period=15, noise_levels=[0.02, "evolution"], noisy_repeats=2,
                   noisy_steps=100, noisy_window=50)
    plan = dict(sampling=dict(base_step=1))
    m = at.measure_seed(run, plan, measure)
    assert m["generations"] == [0, 1, 2] and len(m["pairs"]) == 3
    for row in m["pairs"]:
        assert len(row["noise_free"]["classes"]) == 8 and set(row["noise_free"]["classes"]) <= set("ABMTO")
        assert set(row["noisy"]) == {"0.02", "0.1"}
        assert all(sum(v["windows"].values()) == 2 * 2 for v in row["noisy"].values())
        assert row["three_with_transitions"] == (row["three_attractors"] and row["transitions"])
    counts = at.seed_counts(json.loads(json.dumps(m)))
    assert counts["pairs"] == 3 and 0 <= counts["three"] <= counts["multistable"] <= counts["with_attractor"] <= 3
