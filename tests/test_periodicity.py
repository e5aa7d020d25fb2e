"""tt_jax.turn_taking.analysis.periodicity: the closed-orbit measure on orbits whose answer is known, and on model
output."""

import math

import numpy as np
import pytest

from tt_jax.turn_taking.analysis import periodicity
from tt_jax.turn_taking.analysis.periodicity import closed_orbit, closed_orbits

T = 1001  # a 1000-step game with its start
CENTRE = np.array([600.0, 300.0])


def circle(period, radius=50.0, steps=T, centre=CENTRE, lag=0.5, drift=(0.0, 0.0), radius_of=None):
    """A pair circling `centre` with the given period (steps), B `lag` radians behind A; the centre moves by
    `drift` per step; radius_of(t) replaces the constant radius."""
    t = np.arange(steps, dtype=np.float64)
    w = 2 * np.pi / period
    r = radius if radius_of is None else radius_of(t)
    c = centre[None] + t[:, None] * np.asarray(drift)[None]
    a = c + np.stack([r * np.cos(w * t), r * np.sin(w * t)], -1)
    b = c + np.stack([r * np.cos(w * t - lag), r * np.sin(w * t - lag)], -1)
    return a, b


def test_circle_of_period_37_is_closed():
    a, b = circle(37)
    r = closed_orbit(a, b)
    assert r["periodic"] and r["kind"] == "closed"
    assert r["period"] == pytest.approx(37, abs=1e-6)
    assert r["return_distance"] < 1e-6 and r["return_distance_exact"] < 1e-6 and r["drift"] < 1e-6
    assert r["separation_mean"] == pytest.approx(2 * 50 * math.sin(0.25), rel=1e-6) and r["separation_std"] < 1e-6
    assert r["radius_mean"] > 45 and r["turns_a"] == pytest.approx(600 / 37, abs=0.05) and r["circling"]


def test_circle_of_a_fractional_period_is_closed_through_the_phase_slack():
    a, b = circle(37.3)
    r = closed_orbit(a, b)
    assert r["periodic"] and r["period"] == pytest.approx(37.3, abs=0.05)
    assert r["return_distance"] < 1.0  # chord error of the slack segment only
    assert r["return_distance_exact"] > periodicity.TOLERANCE  # a whole-step lag misses by 0.3 steps of travel


def test_drifting_circle_is_not_closed():
    a, b = circle(37, drift=(0.5, 0.0))
    r = closed_orbit(a, b)
    assert not r["periodic"] and r["period"] is None
    assert r["drift"] > 100 and not r["circling"]  # ~0.5 * (600 - 37) units
    # a creep well below the tolerance per period still adds up over the window
    a, b = circle(37, drift=(0.02, 0.0))
    r = closed_orbit(a, b)
    assert not r["periodic"] and r["kind"] == "drifting" and r["candidate_period"] == pytest.approx(37, abs=0.1)
    assert r["return_distance"] <= periodicity.TOLERANCE < r["drift"]


def test_quasi_periodic_orbit_is_not_closed():
    period = 37
    w2 = math.sqrt(2) * 2 * np.pi / period  # radius modulated at sqrt(2) times the circling frequency
    a, b = circle(period, radius_of=lambda t: 50 + 15 * np.sin(w2 * t))
    r = closed_orbit(a, b)
    assert not r["periodic"] and r["return_distance"] > periodicity.TOLERANCE
    assert r["drift"] < 5 and r["circling"]  # it stays put: it is the return, not the drift, that fails


def test_chaotic_trails_are_not_closed():
    x = np.empty(2 * T + 1)
    x[0] = 0.3
    for n in range(2 * T):
        x[n + 1] = 3.99 * x[n] * (1 - x[n])
    a = CENTRE + 100 * np.stack([x[:T], x[1:T + 1]], -1)  # the logistic map at r = 3.99, scaled to 100 units
    b = CENTRE + 100 * np.stack([x[T:2 * T], x[T + 1:]], -1)
    r = closed_orbit(a, b)
    assert not r["periodic"] and r["kind"] == "open" and r["return_distance"] > 10
    rng = np.random.default_rng(0)
    walk = lambda: CENTRE + np.cumsum(rng.normal(0, 5, (T, 2)), 0)
    r = closed_orbit(walk(), walk())
    assert not r["periodic"] and r["return_distance"] > 10


def test_figure_eight_and_period_doubling_report_the_full_period():
    t = np.arange(T, dtype=np.float64)
    w = 2 * np.pi / 80
    a = CENTRE + np.stack([80 * np.sin(w * t), 40 * np.sin(2 * w * t)], -1)  # a lemniscate of period 80
    b = CENTRE + np.stack([80 * np.sin(w * t - 0.3), 40 * np.sin(2 * (w * t - 0.3))], -1)
    r = closed_orbit(a, b)
    assert r["periodic"] and r["period"] == pytest.approx(80, abs=1e-6)
    assert not r["circling"]  # the figure eight turns one way, then back: no net revolution
    # a circle of period 37 whose radius alternates between two loops: period 74, not 37
    a, b = circle(37, radius_of=lambda t: 50 + 5 * np.cos(np.pi * t / 37))
    r = closed_orbit(a, b)
    assert r["periodic"] and r["period"] == pytest.approx(74, abs=1e-6)


def test_period_beyond_max_period_is_not_closed():
    a, b = circle(350, radius=500)  # ~9 units per step
    r = closed_orbit(a, b)
    assert r["max_period"] == 300 and not r["periodic"] and r["period"] is None
    r = closed_orbit(a, b, max_period=200)
    assert not r["periodic"]
    # with a longer game, the window holds two periods and the same orbit is closed
    a, b = circle(350, radius=500, steps=2001)
    r = closed_orbit(a, b, max_period=800)
    assert r["max_period"] == 800 and r["periodic"] and r["period"] == pytest.approx(350, abs=1e-6)


def test_small_noise_keeps_a_periodic_orbit_closed():
    a, b = circle(37)
    rng = np.random.default_rng(1)
    noise = 0.1  # uniform in [-0.1, 0.1] per coordinate: well below the 2-unit tolerance
    a, b = a + rng.uniform(-noise, noise, a.shape), b + rng.uniform(-noise, noise, b.shape)
    r = closed_orbit(a, b)
    assert r["periodic"] and r["period"] == pytest.approx(37, abs=0.1)
    assert 0 < r["return_distance"] < 4 * noise * 2 and r["drift"] < 0.1


def test_headings_join_the_state():
    a, b = circle(37)
    tangent = np.arange(T) * 2 * np.pi / 37 + np.pi / 2
    r = closed_orbit(a, b, tangent, tangent - 0.5)
    assert r["periodic"] and r["period"] == pytest.approx(37, abs=1e-6)
    spin = np.arange(T) * 2 * np.pi / 37 * math.sqrt(2)  # a heading turning at its own, incommensurate rate
    assert closed_orbit(a, b)["periodic"] and not closed_orbit(a, b, spin, tangent)["periodic"]
    with pytest.raises(ValueError):
        closed_orbit(a, b, tangent, None)


def test_rest_and_bad_input():
    still = np.broadcast_to(CENTRE, (T, 2))
    r = closed_orbit(still, still + [30.0, 0.0])
    assert r["stationary"] and not r["periodic"] and r["kind"] == "fixed point"
    a, b = circle(37)
    a[700] = np.nan
    r = closed_orbit(a, b)
    assert r["kind"] == "invalid" and not r["periodic"]
    assert r.keys() == closed_orbit(*circle(37)).keys()
    with pytest.raises(ValueError):
        closed_orbit(a[:10], b[:10])  # no window after the transient
    with pytest.raises(ValueError):
        closed_orbits(a, b)  # not batched


def test_batched_matches_one_by_one():
    cases = [circle(37), circle(37, drift=(0.5, 0.0)), circle(53.5, radius=80), circle(120, radius=150)]
    rows = closed_orbits(np.stack([a for a, _ in cases]), np.stack([b for _, b in cases]))
    for (a, b), row in zip(cases, rows):
        one = closed_orbit(a, b)
        assert row.keys() == one.keys()
        for k, v in one.items():
            assert row[k] == pytest.approx(v, abs=1e-9) if isinstance(v, float) else row[k] == v
    assert [r["periodic"] for r in rows] == [True, False, True, True]
    assert rows[3]["period"] == pytest.approx(120, abs=1e-6)


def test_on_model_output():
    """Best pairs of the committed export docs/runs/seed0, replayed noise-free for 1000 steps: some pairs that
    the evidence rows call one-sided without noise and noise-induced, and some chaotic turn-takers. The one
    closed orbit among them is generation 6600's circle of the module docstring (R = 0.7 at lag 111, period
    110.27, 7.9 units without the phase slack); the others return nowhere near the tolerance. The table is
    printed for a reader (pytest -s), and kept by pytest otherwise."""
    from tt_jax.run.archive import open_run
    from tt_jax.run.select import best_pairs
    from tt_jax.turn_taking.analysis import trails

    run = open_run("docs/runs/seed0")
    one_sided_induced, chaotic = [5600, 6600, 7200, 7700], [1000, 3000]  # from docs/results/evidence/seed0.json
    generations = one_sided_induced + chaotic
    a, b = best_pairs(run, generations)
    t = trails.trails(a, b, run.config, 1000, 0.0, 0)["noise_free"]
    assert t["a"].shape == (len(generations), 1001, 2)
    rows = dict(zip(generations, closed_orbits(t["a"], t["b"], t["theta_a"], t["theta_b"])))
    positions = dict(zip(generations, closed_orbits(t["a"], t["b"])))
    for g in generations:
        for row in (rows[g], positions[g]):
            for k in ("return_distance", "return_distance_exact", "drift", "separation_mean", "separation_std",
                      "radius_mean", "turns_a", "turns_b", "extent"):
                assert np.isfinite(row[k]), (g, k, row[k])
        kind = "one-sided, noise-induced" if g in one_sided_induced else "chaotic"
        rp, r = positions[g], rows[g]
        period = "-" if rp["candidate_period"] is None else f"{rp['candidate_period']:.2f}"
        print(f"  seed0 gen {g} ({kind}): {rp['kind']}{', circling' if rp['circling'] else ''}, period {period}, "
              f"R {rp['return_distance']:.2f}, exact {rp['return_distance_exact']:.2f}, drift {rp['drift']:.1f}; "
              f"with headings: {r['kind']}")
    closed = positions[6600]
    assert closed["kind"] == "closed" and closed["periodic"] and closed["circling"] and closed["lag"] == 111
    assert closed["period"] == pytest.approx(110.27, abs=0.05)
    assert closed["return_distance"] == pytest.approx(0.71, abs=0.05)  # within the tolerance with the slack,
    assert closed["return_distance_exact"] == pytest.approx(7.94, abs=0.1)  # far outside it without
    assert closed["drift"] < 0.5
    assert rows[6600]["kind"] == "closed" and rows[6600]["period"] == pytest.approx(110.26, abs=0.05)
    # every other pair is open (it never comes back within the tolerance), with or without the headings
    assert {g: (positions[g]["kind"], rows[g]["kind"]) for g in generations if g != 6600} == {
        g: ("open", "open") for g in (5600, 7200, 7700, 1000, 3000)}
    assert all(positions[g]["return_distance"] > 3 * periodicity.TOLERANCE for g in (5600, 7200, 7700, 1000, 3000))
    # the two late one-sided pairs circle a centre that stays put without closing; the rest wander off
    assert {g for g in generations if positions[g]["circling"]} == {6600, 7200, 7700}
