"""scripts/report.py: the run's report, one HTML file. Its numbers against an independent replay, its bad inputs
(one line, exit 2, nothing written), and the page itself in a real browser (headless Chromium from the file
system): no script error, the player draws and follows the chosen generation, and the numbers it shows are the
replay's."""

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.cli import main
from tt_jax.report import data, page
from tt_jax.run.archive import open_run
from tt_jax.run.evolve import evolve
from tt_jax.turn_taking.batch import replay

from conftest import assert_refused, opened_report, stat, tiny_config

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
STEPS = 300
# Tiny, but with games long enough and a rear scope wide enough that the best pairs already exchange the turn a
# few times: the page's switch counts are then numbers worth checking.
CONFIG = tiny_config(generations=6, population=6).replace(game={"episode_lengths": [100, 200], "rear_scope_r": 300.0})


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """A tiny run with real analyses in RUN/analysis, one foreign JSON and one broken one, and its report."""
    path = tmp_path_factory.mktemp("report") / "run"
    evolve(path, config=CONFIG, seed=0)
    for argv in (["classify", "--generations", "all", "--steps", "60", "--transient", "10"],
                 ["noise", "--generations", "0,5", "--levels", "0,0.1,0.2", "--repeats", "2", "--steps", "60"],
                 ["coupling", "--generations", "all", "--steps", "60"]):
        assert main(argv[0], [str(path)] + argv[1:]) == 0
    (path / "analysis" / "custom.json").write_text(json.dumps(
        {"generations": [0, 5], "score": [0.25, 0.5], "summary": {"mean": 0.375}, "options": {"x": 1}}))
    (path / "analysis" / "broken.json").write_text("{not json")
    assert main("report", [str(path), "--steps", str(STEPS), "--generations", "all"]) == 0
    return path


def reference_games(run, generation: int):
    """The best pair of one generation replayed on its own, noise-free and with the run's noise (the report's
    noise key): the Trace and pair_statistics of the two games."""
    a, b = run.elites(generation)
    key = jax.random.fold_in(jax.random.PRNGKey(0), generation)
    trace = replay.play_pairs(np.stack([a[0], a[0]]), np.stack([b[0], b[0]]), jnp.stack([key, key]),
                              jnp.array([0.0, run.config.game.sensor_noise], jnp.float32), run.config, STEPS)
    return trace, replay.pair_statistics(trace, run.config)


def decoded(game: dict) -> dict:
    """A game of the page's data, decoded as the page's script does."""
    s = data.POSITION_SCALE
    track = lambda t: dict(x=np.cumsum(t["x"]) / s, y=np.cumsum(t["y"]) / s,
                           heading=np.cumsum(t["heading"]) / data.HEADING_SCALE)
    flags = np.asarray(game["flags"])
    return dict(a=track(game["a"]), b=track(game["b"]), turn_a=flags & 1, turn_b=(flags >> 1) & 1,
                holder=((flags >> 2) & 3) - 1, switched=(flags >> 4) & 1,
                error_a=np.asarray(game["error_a"]) / data.ERROR_SCALE)


def report_numbers(run_folder) -> dict:
    return page.unpack(page.data_block((run_folder / "report.html").read_text()))


# --- the numbers, in Python --------------------------------------------------------------------------------

@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_pages_games_are_the_replay_to_their_rounding(run_folder):
    run, numbers = open_run(run_folder), report_numbers(run_folder)
    games = numbers["games"]
    assert games["generations"] == [int(g) for g in run.generations] and games["steps"] == STEPS
    switches = []
    for i, g in enumerate(games["generations"]):
        trace, stats = reference_games(run, g)
        for j, variant in enumerate(("noise_free", "noisy")):
            d = decoded(games[variant][i])
            for who, state in (("a", trace.a), ("b", trace.b)):
                # start first, then the position after each step, to the stored 0.1 (headings 0.001)
                assert np.abs(d[who]["x"][1:] - np.asarray(state.x[j])).max() <= 0.05 + 1e-3
                assert np.abs(d[who]["y"][1:] - np.asarray(state.y[j])).max() <= 0.05 + 1e-3
                assert np.abs(d[who]["heading"][1:] - np.asarray(state.theta[j])).max() <= 5e-4 + 1e-5
            assert (d["a"]["x"][0], d["b"]["x"][0]) == (run.config.game.start_a[0], run.config.game.start_b[0])
            np.testing.assert_array_equal(d["turn_a"], np.asarray(trace.turn_a[j]))
            np.testing.assert_array_equal(d["turn_b"], np.asarray(trace.turn_b[j]))
            assert np.abs(d["error_a"] - np.asarray(trace.prediction_error_a[j])).max() <= 5e-4 + 1e-6
            assert d["switched"].sum() == stats.switches[j]
            switches.append(stats.switches[j])
    assert max(switches) > 0, "the tiny run's pairs no longer exchange the turn: the switch checks check nothing"


# needs the module's run and its report (a fixture of over 5 s on the 2-core machine): the full suite (CI) runs it
@pytest.mark.slow
def test_the_noisy_game_is_another_game(run_folder):
    games = report_numbers(run_folder)["games"]
    assert games["noise"] == CONFIG.game.sensor_noise
    assert any(
        decoded(q)["a"]["x"][-1] != decoded(n)["a"]["x"][-1] for q, n in zip(games["noisy"], games["noise_free"])
    )


# needs the module's run and its report (a fixture of over 5 s on the 2-core machine): the full suite (CI) runs it
@pytest.mark.slow
def test_every_analysis_json_becomes_a_panel_and_a_broken_one_a_note(run_folder):
    numbers = report_numbers(run_folder)
    titles = [p["title"] for p in numbers["panels"]]
    kinds = {p["title"].split(".json")[0]: p["kind"] for p in numbers["panels"]}
    assert {"classify", "noise", "coupling", "custom"} <= set(kinds), titles
    labels = next(p for p in numbers["panels"] if p["kind"] == "labels")
    classified = json.loads((run_folder / "analysis" / "classify.json").read_text())
    assert labels["labels"] == [r["label"] for r in classified["pairs"]] and labels["x"] == classified["generations"]
    assert kinds["coupling"] == "heatmap"
    custom = [p for p in numbers["panels"] if p["title"] == "custom.json"]
    assert custom[0]["series"] == [{"name": "score", "y": [0.25, 0.5]}]
    assert ["summary.mean", "0.375"] in custom[1]["rows"]
    assert len(numbers["notes"]) == 1 and "broken.json" in numbers["notes"][0]
    history = open_run(run_folder).history()
    fitness = next(p for p in numbers["history"]["plots"] if p["title"] == "Fitness")
    np.testing.assert_allclose(fitness["series"][0]["y"], history["best_fitness_a"], rtol=1e-3)


# needs the module's run and its report (a fixture of over 5 s on the 2-core machine): the full suite (CI) runs it
@pytest.mark.slow
def test_the_report_is_one_offline_file(run_folder):
    text = (run_folder / "report.html").read_text()
    assert (
        "src=" not in text and "href=" not in text and "http://" not in text.replace("http://www.w3.org/2000/svg", "")
    )
    assert "https://" not in text and "fetch(" not in text


# needs the module's run and its report (a fixture of over 5 s on the 2-core machine): the full suite (CI) runs it
@pytest.mark.slow
def test_bad_inputs(run_folder, tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    run = str(run_folder)  # an --out whose folder cannot be written: test_disk_full (FILE_ERROR, not bad input)
    cases = [([str(tmp_path / "empty")], "run.json"),
             ([run, "--generations", "99"], "generation 99 is not archived"),
             ([run, "--generations", "spread:x"], "--generations"),
             ([run, "--generations", "every:100"], "spread:K"),
             ([run, "--out", str(tmp_path)], "is a folder"),
             ([run, "--steps", "0"], "--steps")]
    for argv, words in cases:
        assert_refused(lambda a: main("report", a), argv, words, capsys, run_folder, tmp_path)


# --- the page, in a browser --------------------------------------------------------------------------------

@pytest.fixture
def report_page(browser, run_folder):
    with opened_report(browser, run_folder) as opened:
        yield opened


def arena(tab) -> str:
    return hashlib.sha256(tab.evaluate("document.getElementById('arena').toDataURL()").encode()).hexdigest()


def seek(tab, step: int):
    tab.fill("#time", str(step))


@pytest.mark.slow
def test_the_page_loads_without_error_and_shows_every_panel(report_page, run_folder):
    tab, errors = report_page
    numbers = report_numbers(run_folder)
    assert tab.locator("#history figure").count() == len(numbers["history"]["plots"])
    assert tab.locator("#analyses figure").count() == len(numbers["panels"])
    assert tab.locator("#notes li").count() == 1
    assert tab.locator("#generation option").count() == len(numbers["games"]["generations"])
    assert tab.locator("#error").is_hidden()
    assert errors == []


@pytest.mark.slow
def test_the_player_draws_steps_and_follows_the_chosen_generation(report_page):
    tab, errors = report_page
    seek(tab, 100)
    before = arena(tab)
    tab.click("#step")
    assert stat(tab, "step") == 101 and arena(tab) != before  # one step on: the canvas changed
    tab.click("#back")
    assert stat(tab, "step") == 100 and arena(tab) == before  # and back: the same picture
    tab.select_option("#generation", "0")
    assert stat(tab, "step") == 100 and arena(tab) != before  # another generation: another trail
    tab.check("#noise")
    assert tab.inner_text("#stat-game").startswith("with noise")
    tab.click("#play")
    tab.wait_for_function(f"Number(document.getElementById('time').value) >= {STEPS}", timeout=20_000)
    assert tab.inner_text("#play") == "play"  # it stopped at the end
    assert errors == []


@pytest.mark.slow
def test_the_pages_numbers_are_the_replays(report_page, run_folder):
    tab, errors = report_page
    run = open_run(run_folder)
    seek(tab, STEPS)
    for g in map(int, run.generations):
        _, stats = reference_games(run, g)
        tab.select_option("#generation", str(g))
        for j, noisy in enumerate((False, True)):
            tab.set_checked("#noise", noisy)
            assert stat(tab, "switches") == stats.switches[j] == stat(tab, "switches-so-far"), (g, noisy)
            assert stat(tab, "tp") == pytest.approx(float(stats.turn_performance[j]), rel=1e-6, abs=1e-9), (g, noisy)
            assert stat(tab, "share") == pytest.approx(float(stats.turn_share_a[j]), rel=1e-6), (g, noisy)
    # The decoded trajectory in the page is the replay's, to the stored rounding.
    trace, _ = reference_games(run, int(run.generations[-1]))
    xs = np.array(tab.evaluate("Array.from(window.report.player.game(window.report.player.games.generations.length - 1,"
                               " false).b.x)"))
    assert np.abs(xs[1:] - np.asarray(trace.b.x[0])).max() <= 0.05 + 1e-3
    assert errors == []


@pytest.mark.slow
def test_the_script_runs(run_folder, tmp_path):
    out = tmp_path / "deep" / "report.html"
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "report.py"), str(run_folder), "--out", str(out),
                           "--generations", "last", "--steps", "50"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert out.exists() and f"wrote {out}" in done.stdout
