"""The analyses of section 4 and the classifier: known answers, internal consistency, and every command line
on a tiny archive (numbers and figure written; bad input one line and exit 2, nothing on disk changed)."""

import json
import shutil

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.cli import analysis as cli
from tt_jax.run import archive
from tt_jax.run.archive import open_run
from tt_jax.run.evolve import evolve
from tt_jax.run import select
from tt_jax.turn_taking.analysis import coupling, lyapunov, noise, prediction, trails, virtual
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.model import game, network, vehicle

from conftest import assert_refused, damage_step, ORBAX_LEFTOVER, tiny_config

CONFIG = tiny_config(generations=8, checkpoint_every=4)


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    path = tmp_path_factory.mktemp("analysis") / "run"
    evolve(path, config=CONFIG, seed=3)
    return path


# --- the Lyapunov exponent on systems with known answers -------------------------------------------------

KEY = jax.random.PRNGKey(0)


def test_lyapunov_of_the_chaotic_logistic_map_is_ln2():
    lam, _ = lyapunov.largest_lyapunov(lambda x: 4 * x * (1 - x), jnp.float32(0.3), 5000, KEY, transient=100)
    assert abs(float(lam) - np.log(2)) < 0.02


def test_lyapunov_of_the_henon_map():
    henon = lambda s: (1 - 1.4 * s[0] ** 2 + s[1], 0.3 * s[0])
    lam, _ = lyapunov.largest_lyapunov(henon, (jnp.float32(0.1), jnp.float32(0.1)), 20000, KEY, transient=100)
    assert abs(float(lam) - 0.419) < 0.01  # the literature's value, 0.419


def test_lyapunov_of_a_stable_period_two_orbit():
    r = 3.2
    x1, x2 = (((r + 1) + s * np.sqrt((r + 1) * (r - 3))) / (2 * r) for s in (1, -1))
    exact = 0.5 * np.log(abs(r * (1 - 2 * x1) * r * (1 - 2 * x2)))  # -0.916: the orbit attracts
    lam, _ = lyapunov.largest_lyapunov(lambda x: r * x * (1 - x), jnp.float32(0.3), 2000, KEY, transient=500)
    assert abs(float(lam) - exact) < 1e-3


def test_lyapunov_of_a_rotation_is_zero():
    c, s = np.cos(0.1), np.sin(0.1)
    lam, _ = lyapunov.largest_lyapunov(lambda p: (c * p[0] - s * p[1], s * p[0] + c * p[1]),
                                       (jnp.float32(1.0), jnp.float32(0.0)), 2000, KEY)
    assert abs(float(lam)) < 1e-5


def test_trail_statistics():
    assert lyapunov.interval_cv([10, 20, 30, 40]) == pytest.approx(0.0)
    assert lyapunov.interval_cv([10, 20, 50]) == pytest.approx(0.5)
    assert np.isnan(lyapunov.interval_cv([10, 20]))
    points = np.array([[0.5, 0.5], [0.7, 0.2], [1.5, 0.5], [10.1, 3.0]])
    assert lyapunov.covered_area(points, cell=1.0) == 3.0
    assert lyapunov.label(1, 0.5, 2, 0.01) == "no turn-taking"
    assert lyapunov.label(5, 0.5, 2, 0.01) == "chaotic"
    assert lyapunov.label(5, 0.001, 2, 0.01) == "regular"
    assert lyapunov.label(50, 0.001, 6, 0.01, share_a=0.9) == "no turn-taking"  # one-sided


# --- live against recorded partner ------------------------------------------------------------------------

@pytest.mark.parametrize("target, unchanged", [("senses", 30), ("trail", 31)])
@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_a_recorded_partner_replays_the_live_game_exactly(run_folder, target, unchanged):
    run = archive.open_run(run_folder)
    a, b = run.elites(7)
    config, steps = run.config, 80
    result = virtual.perturbation_study(a[0], b[0], config, steps=steps, times=[30], strengths=[0.05, 2.0],
                                        repeats=2, target=target)
    assert result["replay_max_deviation"][0] == 0.0
    assert result["live"]["recovered"].shape == (1, 1, 1, 2, 2) and result["strengths"] == [0.05, 2.0]
    # the same cases step by step, from the pieces perturbation_batch plays (its key of pair id 0; the lone
    # "senses" strengths are kick sizes on A's inputs, distances x d0 for the batch)
    scale = config.network.distance_scale if target == "senses" else 1.0
    p = virtual.perturbations(jax.random.fold_in(jax.random.PRNGKey(0), 0), (target,), [30],
                              [0.05 * scale, 2.0 * scale], 2, steps, config)
    flat = jax.tree.map(lambda x: x.reshape(-1, *x.shape[4:]), p)
    weights, weights_a = game.pair_weights(a[0], b[0], config), network.unflatten(a[0], config.network)
    agents, _, f1, f2 = virtual.live_game(weights, virtual.no_perturbation(steps), config)
    recorded_b = vehicle.VehicleState(*(x[:, 1] for x in agents))
    live = jax.vmap(lambda q: virtual.live_game(weights, q, config)[0])(flat)
    seen = jax.vmap(lambda q: virtual.virtual_game(weights_a, recorded_b, (f1, f2), q, config)[0])(flat)
    ref = np.stack([agents.x[:, 0], agents.y[:, 0]], -1)
    departure = lambda x, y: np.hypot(np.asarray(x) - ref[:, 0], np.asarray(y) - ref[:, 1])  # [cases, steps]
    dev_live, dev_virtual = departure(live.x[..., 0], live.y[..., 0]), departure(seen.x, seen.y)
    # a kick on the senses at step 30 moves A from that step's position on; B displaced after step 30 moves
    # A from the next one: before, nothing differs, live or virtual
    for dev in (dev_live, dev_virtual):
        assert np.all(dev[:, :unchanged] == 0.0)
    assert np.all(dev_live[:, unchanged:].max(axis=1) > 0)  # and the live game feels it
    assert np.all(result["live"]["max_departure"] > 0)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_recording_ignores_what_a_does_to_b():
    config = CONFIG
    key_a, key_b = jax.random.split(jax.random.PRNGKey(1))
    a, b = (network.random_genomes(k, 2, config.network) for k in (key_a, key_b))
    agents, _, f1, f2 = virtual.live_game(game.pair_weights(a[0], b[0], config), virtual.no_perturbation(40), config)
    recorded_b = vehicle.VehicleState(*(x[:, 1] for x in agents))
    # a different A against the same recording: B moves exactly as recorded
    other, _, seen = virtual.virtual_game(network.unflatten(a[1], config.network), recorded_b, (f1, f2),
                                          virtual.no_perturbation(40), config)
    np.testing.assert_array_equal(np.asarray(seen.x), np.asarray(recorded_b.x))
    assert not np.array_equal(np.asarray(other.x), np.asarray(agents.x[:, 0]))


# --- prediction at switches, noise-induced turn-taking, coupling --------------------------------------------

def test_switch_window_ratio_finds_error_peaks_at_switches():
    rng = np.random.default_rng(0)
    error = rng.uniform(0.0, 1.0, 500)
    at = np.array([50, 150, 250, 350, 450])
    peaked = error.copy()
    for s in at:
        peaked[s - 3: s + 4] += 3.0
    row = prediction.switch_window_ratio(peaked, at, window=5, permutations=200, rng=rng)
    assert row["ratio"] > 2 and row["p_value"] < 0.02
    flat = prediction.switch_window_ratio(error, at, window=5, permutations=200, rng=rng)
    assert 0.7 < flat["ratio"] < 1.3 and flat["p_value"] > 0.05
    assert prediction.switch_window_ratio(error, np.array([], int), 5, 10, rng)["ratio"] is None


def test_a_switch_ratio_without_data_is_undefined_and_says_why():
    """No switch, windows over every step, or no error at all: no ratio (it was None without a reason, inf for
    0 / 0, and a null draw covering every step counted as a ratio of 1)."""
    rng = np.random.default_rng(0)
    error = rng.uniform(0.0, 1.0, 40)
    cases = ((error, [], "no role switch"), (error, [10, 30], "every step"), (np.zeros(40), [20], "error is 0"))
    for series, at, why in cases:
        row = prediction.switch_window_ratio(series, np.array(at, int), 10, 50, rng)
        assert row["ratio"] is None and row["p_value"] is None and why in row["undefined"], (at, row)
    # 2 switches with windows of 10 in 42 steps: some random placements cover every step and are left out
    row = prediction.switch_window_ratio(rng.uniform(0.0, 1.0, 42), np.array([5, 20]), 10, 200, rng)
    assert row["undefined"] is None and 0 < row["permutations_used"] < 200
    assert row["p_value"] >= 1 / (1 + row["permutations_used"])


def test_noise_induced_verdicts():
    levels = [0.0, 0.1, 0.2]
    # pair 0 takes turns only from noise 0.2; pair 1 always; pair 2 never
    tp = np.array([[0.0, 0.02, 0.3], [0.4, 0.4, 0.35], [0.0, 0.0, 0.0]])[:, :, None].repeat(4, -1)
    sw = np.array([[0, 1, 8], [10, 9, 9], [0, 0, 0]], float)[:, :, None].repeat(4, -1)
    share = np.array([[1.0, 0.9, 0.5], [0.5, 0.5, 0.5], [0.5, 0.5, 0.5]])[:, :, None].repeat(4, -1)
    v = noise.noise_induced(dict(turn_performance=tp, switches=sw, turn_share_a=share), levels, 0.1, 6)
    assert v[0]["noise_induced"] and v[0]["critical_noise"] == 0.2 and v[0]["noise_free_one_sided"]
    assert not v[1]["noise_induced"] and v[1]["noise_free_turn_taking"]
    assert not v[2]["noise_induced"] and v[2]["critical_noise"] is None


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_noise_sweep_at_zero_noise_is_the_noise_free_game(run_folder):
    run = archive.open_run(run_folder)
    a, b = run.elites(7)
    sweep = noise.noise_sweep(a[:2], b[:2], run.config, [0.0, 0.2], repeats=3, steps=60)
    assert sweep["turn_performance"].shape == (2, 2, 3)
    assert np.all(sweep["turn_performance"][:, 0] == sweep["turn_performance"][:, :1])  # no noise, no spread
    free = replay.best_pair_statistics(a[0], b[0], run.config, steps=60)
    assert sweep["turn_performance"][0, 0, 0] == pytest.approx(free.turn_performance[0])


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_coupling_matrix_in_batches_equals_one_batch(run_folder):
    run = archive.open_run(run_folder)
    gens = [0, 3, 7]
    best_a = np.stack([run.elites(g)[0][0] for g in gens])
    best_b = np.stack([run.elites(g)[1][0] for g in gens])
    whole = coupling.coupling_matrix(best_a, best_b, run.config, 60, 0.0, 1)
    parts = coupling.coupling_matrix(best_a, best_b, run.config, 60, 0.0, 1, batch=4)
    np.testing.assert_allclose(parts["turn_performance"], whole["turn_performance"], atol=1e-6)
    own = trails.trails(best_a, best_b, run.config, 60, 0.0)["noise_free"]["turn_performance"]
    np.testing.assert_allclose(np.diag(whole["turn_performance"]), own, atol=1e-6)


# --- the command lines --------------------------------------------------------------------------------------

SMALL = {"trails": [], "noise": ["--levels", "0:0.2:3", "--repeats", "2"], "prediction": ["--permutations", "20"],
         "virtual": ["--times", "20", "--repeats", "2"], "coupling": ["--generations", "spread:3"],
         "classify": ["--generations", "all", "--transient", "5"], "evolution": ["--generations", "spread:4"]}


@pytest.mark.parametrize("name", list(SMALL))
@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_every_analysis_writes_its_numbers_and_figure(name, run_folder, tmp_path, capsys):
    assert cli.main(name, [str(run_folder), "--out", str(tmp_path), "--steps", "60", *SMALL[name]]) == 0
    numbers = json.loads((tmp_path / f"{name}.json").read_text())
    assert numbers["run"] == str(run_folder) and numbers["options"]["steps"] == 60
    assert list(tmp_path.glob(f"{name}*.png"))
    assert "wrote" in capsys.readouterr().out


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_classify_labels_every_chosen_generation(run_folder, tmp_path):
    assert cli.main("classify", [str(run_folder), "--out", str(tmp_path), "--steps", "60", "--generations", "all",
                                 "--transient", "5"]) == 0
    numbers = json.loads((tmp_path / "classify.json").read_text())
    assert [p["generation"] for p in numbers["pairs"]] == list(range(8))
    assert all(p["label"] in ("regular", "chaotic", "no turn-taking") for p in numbers["pairs"])
    assert all(np.isfinite(p["lyapunov"]) for p in numbers["pairs"])  # the tangent dynamics of the real game
    assert sum(numbers["counts"].values()) == 8


def test_animation_is_written(run_folder, tmp_path):
    out = tmp_path / "a.gif"
    assert (
        cli.animate_main([str(run_folder), "--generation", "5", "--steps", "20", "--every", "4", "--out", str(out)])
        == 0
    )
    assert out.read_bytes()[:3] == b"GIF"


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_figures_renders_a_subset(run_folder, tmp_path, capsys):
    assert cli.figures_main([str(run_folder), "--out", str(tmp_path), "--only", "trails,evolution"]) == 0
    assert {p.name for p in tmp_path.glob("*.png")} >= {"trails.png", "evolution_1.png", "evolution_2.png"}


@ORBAX_LEFTOVER
def test_bad_analysis_inputs_give_one_line_and_exit_2(run_folder, tmp_path, capsys):
    corrupt = tmp_path / "corrupt"
    shutil.copytree(run_folder, corrupt)
    damage_step(corrupt, 8)
    cases = [
        (lambda a: cli.main("trails", a), [str(tmp_path / "missing")], "does not exist"),
        (lambda a: cli.main("trails", a), [str(run_folder), "--generations", "99"], "not archived"),
        (lambda a: cli.main("trails", a), [str(run_folder), "--generations", "x"], "expected"),
        (lambda a: cli.main("trails", a), [str(corrupt), "--generations", "6"], "unreadable"),
        (lambda a: cli.main("noise", a), [str(run_folder), "--levels", "0,-1"], ">= 0"),
        (lambda a: cli.main("virtual", a), [str(run_folder), "--times", "5000"], "before the game's end"),
        (lambda a: cli.main("virtual", a), [str(run_folder), "--generations", "0,1"], "one generation"),
        (lambda a: cli.main("coupling", a), [str(run_folder), "--focus-a", "1", "--generations", "0,2"], "focus"),
        (lambda a: cli.main("classify", a), [str(run_folder), "--steps", "0"], ">= 1"),
        (lambda a: cli.animate_main(a), [str(run_folder), "--out", str(tmp_path / "a.txt")], ".gif or .mp4"),
        (lambda a: cli.animate_main(a), [str(run_folder), "--generation", "spread:3"], "one generation"),
        (lambda a: cli.figures_main(a), [str(run_folder), "--out", str(tmp_path / "f"), "--only", "nope"], "unknown"),
    ]
    for main, argv, words in cases:
        assert_refused(main, argv, words, capsys, tmp_path, run_folder)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_diversity_compares_structures(run_folder, tmp_path):
    other = tmp_path / "one"
    evolve(other, config=tiny_config(generations=8, checkpoint_every=4, structure="one_population"), seed=3)
    assert cli.diversity_main([str(run_folder), str(other), "--out", str(tmp_path / "d"), "--steps", "60",
                               "--generations", "spread:4"]) == 0
    result = json.loads((tmp_path / "d" / "diversity.json").read_text())
    assert set(result["by_structure"]) == {"two_populations", "one_population"}
    assert all(r["behavioural_diversity"] >= 0 for r in result["runs"])
    assert (tmp_path / "d" / "diversity.png").exists()


def test_the_targets_say_how_many_generations_their_means_cover(run_folder):
    """A run shorter than the window: the noisy means cover the generations there are, and say how many; the
    running-mean target is undefined (None), not missed (False)."""
    from tt_jax.turn_taking.analysis import targets

    run = open_run(run_folder)  # 8 generations
    short = targets.measure(run, 7, window=50, steps=40)
    assert short["window_generations"] == 8 and short["tp_target"] is None and short["first_generation_tp_0_5"] is None
    assert short["turn_performance"] == pytest.approx(np.mean(run.history()["pair_turn_performance"]))
    full = targets.measure(run, 7, window=4, steps=40)
    assert full["window_generations"] == 4 and isinstance(full["tp_target"], bool)
    assert full["turn_performance"] == pytest.approx(np.mean(run.history()["pair_turn_performance"][4:]))


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_targets_and_exported_pairs_replay(run_folder, tmp_path):
    from tt_jax.turn_taking.analysis import targets

    assert cli.targets_main([str(run_folder), "--out", str(tmp_path), "--export", "0,7"]) == 0
    rows = json.loads((tmp_path / "targets.json").read_text())
    assert rows[0]["generation"] == 7 and rows[0]["seed"] == 3
    pairs = targets.load_pairs(tmp_path / "best_pairs_seed3.npz")
    run = archive.open_run(run_folder)
    assert pairs["config"] == run.config and pairs["generations"].tolist() == [0, 7]
    np.testing.assert_array_equal(pairs["genomes_a"][1], run.elites(7)[0][0])
    free = replay.best_pair_statistics(pairs["genomes_a"][1], pairs["genomes_b"][1], pairs["config"], steps=1000)
    assert rows[0]["noise_free_switches"] == free.switches[0]


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_analyses_leave_the_callers_matplotlib_backend_alone(tmp_path):
    """Importing and running an analysis in a notebook must not switch the notebook's backend (no
    matplotlib.use, no pyplot state): checked in a fresh interpreter whose backend was chosen first."""
    script = f"""
import matplotlib
matplotlib.use("svg")
import tt_jax.turn_taking.analysis.trails as t, tt_jax.study.common as common, jax
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import network
import sys
config = Config().replace(vehicle={{"substeps": 10}})
g = network.random_genomes(jax.random.PRNGKey(0), 2, config.network)
result = t.trails(g[:1], g[1:], config, 30, 0.0)
common.write_figure(__import__("pathlib").Path(r"{tmp_path}"), "trails", t.plot(result, [0]))
print(matplotlib.get_backend(), "pyplot" in sys.modules)
"""
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300, check=True)
    assert out.stdout.split() == ["svg", "False"]
    assert (tmp_path / "trails.png").stat().st_size > 1000


def test_prediction_skill_is_one_for_a_perfect_predictor_and_zero_for_its_baseline():
    rng = np.random.default_rng(0)
    targets = rng.uniform(0, 1, (2, 50, 3))
    perfect = prediction.skill(targets, targets)
    for name in prediction.BASELINES:
        np.testing.assert_allclose(perfect[name]["per_neuron"], 1.0)
    mean = np.broadcast_to(targets.mean(axis=-2, keepdims=True), targets.shape)
    constant = prediction.skill(mean, targets)
    np.testing.assert_allclose(constant["constant"]["per_neuron"], 0.0, atol=1e-12)
    np.testing.assert_allclose(constant["constant"]["all"], 0.0, atol=1e-12)
    previous = np.concatenate([targets[:, :1], targets[:, :-1]], axis=1)  # y(t) for y(t+1)
    np.testing.assert_allclose(prediction.skill(previous, targets)["persistence"]["all"], 0.0, atol=1e-12)
    # a ramp is extrapolated exactly by the linear baseline: an agent that only persists is worse than it
    ramp = np.linspace(0, 1, 50)[None, :, None].repeat(3, axis=-1)
    lagged = np.concatenate([ramp[:, :1], ramp[:, :-1]], axis=1)
    assert prediction.skill(lagged, ramp)["linear"]["all"][0] < -1e6


def test_a_skill_against_a_baseline_that_never_errs_is_not_a_number_from_a_floor():
    """Constant inputs: persistence is exact. An agent that errs is infinitely worse (-inf), one that does not
    has an undefined skill (nan), and the share of an error that is 0 throughout is undefined too."""
    still = np.full((1, 30, 3), 0.25)
    noisy = still + np.random.default_rng(0).normal(0, 0.01, still.shape)
    assert prediction.skill(noisy, still)["persistence"]["all"][0] == -np.inf
    assert np.isnan(prediction.skill(still, still)["persistence"]["all"][0])
    assert np.isnan(prediction.skill(still, still)["persistence"]["per_neuron"][0]).all()
    wrap = prediction.wrap_error_share(still, still)
    assert np.isnan(wrap["agent"][0]) and np.isnan(wrap["persistence"][0]) and wrap["steps"][0] == 0


def test_the_switch_steps_of_trails_are_each_games_turn_holder(run_folder):
    """trails computes every game's switch flags in one compiled call; they are fitness.turn_holder's, game by game."""
    from tt_jax.turn_taking.model import fitness

    run = open_run(run_folder)
    a, b = select.best_pairs(run, [3, 5, 7])
    t = trails.trails(a, b, run.config, 120, 0.2)
    for name in ("noise_free", "noisy"):
        for i in range(3):
            _, switched, _ = fitness.turn_holder(jnp.asarray(t[name]["turn_a"][i]), jnp.asarray(t[name]["turn_b"][i]),
                                                 run.config.game.min_turn_hold)
            np.testing.assert_array_equal(t[name]["switch_steps"][i], np.flatnonzero(np.asarray(switched)))
            np.testing.assert_array_equal(t[name]["switch_steps"][i], trails.switch_steps(
                t[name]["turn_a"][i], t[name]["turn_b"][i], run.config.game.min_turn_hold))


def test_prediction_analysis_reports_skill_and_the_baselines_ratio(run_folder):
    run = open_run(run_folder)
    a, b = select.best_pairs(run, [5])
    result = prediction.prediction_at_switches(a, b, run.config, 80, 5, 20)
    row = result["per_pair"][0]
    assert set(row["skill_a"]) == set(prediction.BASELINES) and len(row["skill_b"]["linear"]["per_neuron"]) == 3
    assert row["persistence"]["switches"] == row["switches"]
    assert row["predicts"] == (min(row["skill_a"]["persistence"]["all"], row["skill_b"]["persistence"]["all"]) > 0)
