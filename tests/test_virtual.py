"""Section 4.3 over many pairs (tt_jax.turn_taking.analysis.virtual.perturbation_batch): the six readings of the
perturbation, exactness where nothing is perturbed, batching, the break summary and its statistics
(tt_jax.study.stats), and the one-pair wrapper perturbation_study with the command on top of it. That A
against B's unperturbed recording replays the live game exactly is tests/test_analysis.py's
test_a_recorded_partner_replays_the_live_game_exactly (and here every batch's replay_max_deviation is 0)."""

import json
import math
from pathlib import Path

import jax
import numpy as np
import pytest

from tt_jax.cli import analysis as cli
from tt_jax.config import ConfigError
from tt_jax.study import stats
from tt_jax.turn_taking.analysis import virtual
from tt_jax.turn_taking.model import game, network, vehicle

from conftest import assert_refused, tiny_config

CONFIG = tiny_config()  # the fixture's config
FIXTURE = Path(__file__).parent / "fixtures" / "archive_two_populations"
STEPS, TIMES, REPEATS = 90, [30, 50], 2


@pytest.fixture(scope="module")
def genomes():
    return np.asarray(network.random_genomes(jax.random.PRNGKey(5), 6, CONFIG.network)).reshape(2, 3, -1)


@pytest.fixture(scope="module")
def batch(genomes):
    return virtual.perturbation_batch(genomes[0], genomes[1], CONFIG, STEPS, TIMES, [0.0, 3.0], REPEATS, seed=1,
                                      chunk=2)


def recording(genome_a, genome_b, steps=STEPS):
    agents, turn, f1, f2 = jax.jit(lambda a, b: virtual.live_game(
        game.pair_weights(a, b, CONFIG), virtual.no_perturbation(steps), CONFIG))(genome_a, genome_b)
    return agents, turn, (f1, f2), vehicle.VehicleState(*(x[:, 1] for x in agents))


def against(genome_a, recorded_b, forces, p, open_loop=False):
    return jax.jit(lambda a, b, f, q: virtual.virtual_game(network.unflatten(a, CONFIG.network), b, f, q, CONFIG,
                                                           open_loop))(genome_a, recorded_b, forces, p)


def one_case(target, strength, t0=30, repeat=0, steps=STEPS):
    p = virtual.perturbations(jax.random.fold_in(jax.random.PRNGKey(1), 0), (target,), [t0], [strength], repeat + 1,
                              steps, CONFIG)
    return jax.tree.map(lambda x: x[0, 0, 0, repeat], p)


# --- the readings of the perturbation ------------------------------------------------------------------------

@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_zero_strength_gives_zero_departure_for_every_target(batch):
    assert batch["targets"] == list(virtual.TARGETS)
    assert np.all(batch["replay_max_deviation"] == 0.0)
    for partner in virtual.PARTNERS:
        r = batch[partner]
        assert r["max_departure"].shape == (3, 6, 2, 2, REPEATS)
        assert np.all(r["max_departure"][:, :, :, 0] == 0.0), partner
        assert np.all(np.isnan(r["time_to_divergence"][:, :, :, 0]))
        # unperturbed: the switches after t0 + settle are the unperturbed game's
        np.testing.assert_array_equal(r["switches"][:, :, :, 0],
                                      np.broadcast_to(batch["unperturbed_switches"][:, None, :, None], (3, 6, 2, 2)))
        assert np.all(batch["curves"][partner][:, :, 0] == 0.0)
    # and a perturbation of 3 units moves A, live and virtual, for every target
    for partner in virtual.PARTNERS:
        assert np.all(batch[partner]["max_departure"][:, :, :, 1].max(-1) > 0), partner


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_perturbations_are_what_the_docstring_says():
    s, t0, radius = 3.0, 30, CONFIG.vehicle.radius
    t = np.arange(STEPS)
    trail, blip, noise, heading, loop, senses = (one_case(g, s) for g in virtual.TARGETS)
    length = lambda o: np.linalg.norm(np.asarray(o), axis=-1)
    np.testing.assert_allclose(length(trail.offset), np.where(t >= t0, s, 0), rtol=1e-6)
    assert np.all(np.asarray(trail.offset)[t0:] == np.asarray(trail.offset)[t0])  # one vector, from t0 on
    np.testing.assert_allclose(length(blip.offset), np.where(t == t0, s, 0), rtol=1e-6)
    np.testing.assert_array_equal(np.asarray(blip.offset)[t0], np.asarray(trail.offset)[t0])  # the same u
    np.testing.assert_allclose(length(noise.offset), np.where(t >= t0, s, 0), rtol=1e-6)
    assert len(np.unique(np.asarray(noise.offset)[t0:, 0])) == STEPS - t0  # a new direction every step
    np.testing.assert_allclose(np.abs(heading.heading), np.where(t >= t0, s / radius, 0), rtol=1e-6)
    assert len(np.unique(np.sign(np.asarray(heading.heading)[t0:]))) == 2
    np.testing.assert_allclose(np.abs(loop.heading), np.where(t >= t0, s / radius, 0), rtol=1e-6)
    np.testing.assert_array_equal(np.asarray(loop.open_loop), t > t0)
    assert not np.any(np.asarray(trail.open_loop))
    kick = np.asarray(senses.kick)
    assert np.all(kick[t != t0] == 0) and np.all(np.abs(kick[t0]) <= s / CONFIG.network.distance_scale)
    assert np.all(np.asarray(senses.offset) == 0) and np.all(np.asarray(senses.heading) == 0)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_a_blip_differs_from_the_recording_only_at_t0(genomes):
    agents, _, forces, rec = recording(genomes[0, 0], genomes[1, 0])
    p = one_case("blip", 3.0)
    _, _, seen = against(genomes[0, 0], rec, forces, p)
    differs = [np.flatnonzero(np.asarray(getattr(seen, f)) != np.asarray(getattr(rec, f))) for f in rec._fields]
    assert [d.tolist() for d in differs[:2]] == [[30], [30]] and all(len(d) == 0 for d in differs[2:])
    np.testing.assert_allclose([seen.x[30] - rec.x[30], seen.y[30] - rec.y[30]], np.asarray(p.offset[30]), atol=1e-4)
    # live: B one step away and back, so it does not stay displaced as with "trail"
    live = lambda q: jax.jit(lambda a, b: virtual.live_game(game.pair_weights(a, b, CONFIG), q, CONFIG))(
        genomes[0, 0], genomes[1, 0])[0]
    blip, trail = live(p), live(one_case("trail", 3.0))
    assert np.all(np.asarray(blip.x)[:30] == np.asarray(agents.x)[:30])
    step_31 = lambda s: np.hypot(s.x[31, 1] - agents.x[31, 1], s.y[31, 1] - agents.y[31, 1])
    assert float(step_31(trail)) > 2.0 > float(step_31(blip))


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_open_loop_with_no_perturbation_replays_b_exactly(genomes):
    agents, _, forces, rec = recording(genomes[0, 0], genomes[1, 0])
    p = one_case("open_loop", 0.0)
    assert np.asarray(p.open_loop)[31:].all()
    a, _, seen = against(genomes[0, 0], rec, forces, p, open_loop=True)
    for f in rec._fields:
        np.testing.assert_array_equal(np.asarray(getattr(seen, f)), np.asarray(getattr(rec, f)), err_msg=f)
    np.testing.assert_array_equal(np.asarray(a.x), np.asarray(agents.x[:, 0]))
    # the recorded forces are B's, step by step: a plain replay from each recorded state matches the next one
    # to float32 rounding (not bitwise: see virtual_game)
    before = jax.tree.map(lambda x: x[:-1], rec)
    again = jax.jit(lambda s, f1, f2: vehicle.advance(s, f1, f2, CONFIG.vehicle))(before, forces[0][1:], forces[1][1:])
    for f in ("x", "y", "v", "omega"):
        np.testing.assert_allclose(np.asarray(getattr(again, f)), np.asarray(getattr(rec, f))[1:], atol=1e-4)


@pytest.mark.slow  # over 5 s on the 2-core machine (compiles the open-loop games)
def test_open_loop_bends_b_away_from_its_recording(genomes):
    _, _, forces, rec = recording(genomes[0, 0], genomes[1, 0])
    p = one_case("open_loop", 3.0)
    _, _, seen = against(genomes[0, 0], rec, forces, p, open_loop=True)
    turned = float(seen.theta[30] - rec.theta[30])
    assert abs(abs(turned) - 3.0 / CONFIG.vehicle.radius) < 1e-5
    assert np.all(np.asarray(seen.x)[:31] == np.asarray(rec.x)[:31])  # at t0 only turned, not moved
    gap = np.hypot(np.asarray(seen.x) - np.asarray(rec.x), np.asarray(seen.y) - np.asarray(rec.y))
    # B keeps its recorded speed and turn rate but heads elsewhere: the gap grows, and B is not just shifted
    assert gap[-1] > gap[40] > 0
    shift = np.stack([seen.x - rec.x, seen.y - rec.y], -1)[31:]
    assert np.ptp(shift[:, 0]) > 0.1
    np.testing.assert_allclose(np.asarray(seen.v), np.asarray(rec.v), atol=1e-4)


@pytest.mark.slow  # needs a fixture of over 5 s on the 2-core machine: the full suite (CI) runs it
def test_a_batch_of_pairs_is_each_pair_alone(genomes, batch):
    for i in range(3):
        alone = virtual.perturbation_batch(genomes[0, i : i + 1], genomes[1, i : i + 1], CONFIG, STEPS, TIMES,
                                           [0.0, 3.0], REPEATS, seed=1, chunk=2)
        for partner in virtual.PARTNERS:
            for k, v in alone[partner].items():
                np.testing.assert_array_equal(v[0], batch[partner][k][i], err_msg=f"{partner} {k} pair {i}")
            np.testing.assert_array_equal(alone["curves"][partner][0], batch["curves"][partner][i])
        np.testing.assert_array_equal(alone["unperturbed_switches"][0], batch["unperturbed_switches"][i])


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_a_turn_taking_pair_recovers_from_nothing_and_the_switches_are_counted_after_settling():
    from tt_jax.turn_taking.analysis import targets, trails

    export = targets.load_pairs(Path(__file__).parents[1] / "docs/results/best_pairs_seed0_every100.npz")
    a, b, config = export["genomes_a"][1:2], export["genomes_b"][1:2], export["config"]  # generation 101: regular
    r = virtual.perturbation_batch(a, b, config, 200, [30], [0.0], 2, targets=("trail",), settle=10)
    free = trails.trails(a, b, config, 200, 0.0)["noise_free"]
    later = [s for s in free["switch_steps"][0] if s > 40]
    assert len(later) >= 5 and r["unperturbed_switches"][0, 0] == len(later)
    assert r["required_switches"][0, 0] == math.ceil(len(later) / 2)
    assert r["assessable"].all() and r["virtual"]["recovered"].all() and r["live"]["recovered"].all()


def test_bad_targets_and_times_are_refused(genomes):
    with pytest.raises(ValueError, match="targets"):
        virtual.perturbation_batch(genomes[0], genomes[1], CONFIG, STEPS, TIMES, [1.0], 1, targets=("shake",))
    with pytest.raises(ValueError, match="times"):
        virtual.perturbation_batch(genomes[0], genomes[1], CONFIG, STEPS, [STEPS], [1.0], 1)


# --- breaking, by label ----------------------------------------------------------------------------------------

def fake_result(recovered, assessable, ttd=None):
    """A perturbation_batch result with given recovered [N, 1, 1, 1, R] and assessable [N, 1]."""
    recovered = np.asarray(recovered, bool)
    ttd = np.full(recovered.shape, np.nan) if ttd is None else np.asarray(ttd, float)
    part = dict(recovered=recovered, time_to_divergence=ttd)
    return dict(targets=["trail"], times=[340], strengths=[1.0], assessable=np.asarray(assessable, bool),
                live=part, virtual=part)


def test_break_summary_counts_majorities_and_predicts_with_lambda():
    # 4 repeats: broken when 3 or 4 fail; 2 of 4 is a tie, not broken
    fails = [4, 3, 2, 0, 4, 1, 0, 3]
    rec = np.array([[True] * (4 - f) + [False] * f for f in fails])[:, None, None, None, :]
    labels = np.array(["chaotic"] * 4 + ["regular"] * 3 + ["no turn-taking"])
    assess = np.array([True] * 7 + [True])[:, None]
    assess[3] = False  # pair 3 is not assessable: it counts for neither side
    brk, ok = virtual.broken(fake_result(rec, assess), "virtual", "trail", None, 0)
    assert brk.tolist() == [True, True, False, False, True, False, False, True] and ok.tolist()[3] is False
    scores = np.array([0.3, 0.2, 0.1, 9.0, 0.25, -0.1, -0.2, 5.0])
    rows = virtual.break_summary(fake_result(rec, assess), labels, scores, permutations=500)
    assert len(rows) == 2 * 1 * 2 * 1  # partners x targets x (t0, all) x strengths
    row = rows[0]
    assert row["chaotic"]["pairs"] == 3 and row["chaotic"]["broken"] == 2
    assert row["regular"]["pairs"] == 3 and row["regular"]["broken"] == 1
    np.testing.assert_allclose(row["chaotic"]["ci"], stats.wilson_interval(2, 3))
    # among the 6 assessable turn-taking pairs, the broken (0.3, 0.2, 0.25) all score above the rest (0.1, -0.1, -0.2)
    assert row["auc"]["broken"] == 3 and row["auc"]["unbroken"] == 3 and row["auc"]["auc"] == 1.0
    assert row["auc"]["p_normal"] == pytest.approx(stats.mann_whitney_p([0.3, 0.2, 0.25], [0.1, -0.1, -0.2]))
    labels_, scores_ = virtual.from_rows([dict(label="regular", lambda_a_given_b_ft=0.1),
                                          dict(label="chaotic", lambda_a_given_b_ft=None)])
    assert labels_.tolist() == ["regular", "chaotic"] and scores_[0] == 0.1 and np.isnan(scores_[1])


def test_break_summary_median_time_to_divergence_counts_never_as_infinite():
    ttd = np.array([[5, 7, 9, np.nan], [np.nan] * 4, [10, 10, 10, np.nan]], float)[:, None, None, None, :]
    rec = np.ones_like(ttd, bool)
    rows = virtual.break_summary(fake_result(rec, np.ones((3, 1), bool), ttd), ["chaotic"] * 3, permutations=0)
    # per pair: 8, inf (never), 10 -> the median 10
    assert rows[0]["chaotic"]["median_time_to_divergence"] == 10.0
    assert rows[0]["chaotic"]["broken"] == 0 and rows[0]["auc"]["p_permutation"] is None


# --- the command line ------------------------------------------------------------------------------------------

@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_virtual_command_takes_several_targets(tmp_path, capsys):
    assert cli.VIRTUAL_TARGETS == virtual.TARGETS
    code = cli.main("virtual", [str(FIXTURE), "--out", str(tmp_path), "--steps", "60", "--times", "20",
                                "--repeats", "2", "--target", "all", "--settle", "10"])
    assert code == 0, capsys.readouterr().err
    numbers = json.loads((tmp_path / "virtual.json").read_text())
    assert numbers["targets"] == list(virtual.TARGETS) and numbers["strengths"] == [0.1, 1.0, 10.0]
    assert len(numbers["cases"]) == 2 * 6 * 1 * 3 and (tmp_path / "virtual.png").exists()
    assert numbers["options"]["target"] == "all"
    assert cli.parser("virtual").parse_args([".", "--target", "noise,blip"]).target == "noise,blip"
    assert_refused(lambda a: cli.main("virtual", a), [str(FIXTURE), "--target", "trail,shake"], "comma list", capsys,
                   FIXTURE)
    assert_refused(lambda a: cli.main("virtual", a), [str(FIXTURE), "--target", "blip,blip"], "without repeats",
                   capsys, FIXTURE)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_one_pair_study_and_the_command_are_the_batch_of_that_pair(tmp_path, capsys):
    """perturbation_study (a wrapper, no longer a second implementation) and the command give the
    recovered / broken cases of perturbation_batch on the same pair; generation 3000 of the committed seed-0
    export turn-takes, and at these strengths some cases break (live and virtual differ)."""
    from tt_jax.run.archive import open_run
    from tt_jax.run import select

    run_dir = Path(__file__).parents[1] / "docs/runs/seed0"
    run = open_run(run_dir)
    a, b = select.best_pairs(run, [3000])
    steps, times, repeats = 200, [30], 3
    code = cli.main("virtual", [str(run_dir), "--out", str(tmp_path), "--generations", "3000", "--steps", str(steps),
                                "--times", "30", "--repeats", str(repeats), "--strengths", "10,100", "--settle", "10"])
    assert code == 0, capsys.readouterr().err
    numbers = json.loads((tmp_path / "virtual.json").read_text())
    direct = virtual.perturbation_batch(a[:1], b[:1], run.config, steps, times, [10.0, 100.0], repeats,
                                        targets=("trail",), settle=10)
    assert numbers["targets"] == ["trail"] and numbers["strength_unit"] == "distance"
    assert numbers["cases"] == json.loads(json.dumps(virtual.pair_summary(direct)))
    broke = [(r["partner"], r["strength"]) for r in numbers["cases"] if r["broken"]]
    assert broke and len(broke) < len(numbers["cases"])  # the test compares something
    rates = {k: float(direct[k]["recovered"].mean()) for k in virtual.PARTNERS}
    assert numbers["summary"] == dict(cases=6, assessable_cases=6, live_recovery_rate=rates["live"],
                                      virtual_recovery_rate=rates["virtual"])
    assert (tmp_path / "virtual.png").exists()
    # the wrapper itself, with the lone "senses" target's unit: kick sizes on A's inputs = distances / d0
    study = virtual.perturbation_study(a[0], b[0], run.config, steps, times, [0.1, 1.0], repeats, target="senses",
                                       settle=10)
    d0 = run.config.network.distance_scale
    direct = virtual.perturbation_batch(a[:1], b[:1], run.config, steps, times, [0.1 * d0, 1.0 * d0], repeats,
                                        targets=("senses",), settle=10)
    assert study["strengths"] == [0.1, 1.0] and study["strength_unit"] == "input kick"
    for partner in virtual.PARTNERS:
        for k, v in direct[partner].items():
            np.testing.assert_array_equal(study[partner][k], v, err_msg=f"{partner} {k}")
        for si in range(2):
            np.testing.assert_array_equal(virtual.broken(study, partner, "senses", strength_index=si)[0],
                                          virtual.broken(direct, partner, "senses", strength_index=si)[0])
    with pytest.raises(ConfigError, match="target must be among"):
        virtual.perturbation_study(a[0], b[0], run.config, steps, times, [1.0], 1, target="shake")
