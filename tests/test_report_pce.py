"""scripts/report.py on a perceptual crossing run: the ring player's numbers against the model's own trial
(`tt_jax.pce.dynamics.agents.trial` and `touch`, computed here independently), its bad inputs (one line, exit 2, nothing
written), the turn-taking page still made of its own template and script whole, and the ring page in a real
browser (headless Chromium from the file system), where that is installed."""

import hashlib
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax import tasks
from tt_jax.cli import main
from tt_jax.config import ConfigError
from tt_jax.pce.batch import trace
from tt_jax.pce.model import dynamics, performance, trials
from tt_jax.report import page, ring
from tt_jax.run.archive import open_run
from tt_jax.run.evolve import evolve

from conftest import assert_refused, opened_report, stat

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = Path("/usr/bin/chromium")
# tests/test_tasks.py's TINY, for 3 generations
TINY = {"task": "perceptual_crossing",
        "pce": {"agent": {"num_neurons": 1}, "trials": {"num_steps": 60, "num_trials": 3},
                "performance": {"function": "DISTANCE"}},
        "ga": {"population": 6, "elites": 2, "generations": 3, "checkpoint_every": 2}}
TT_RUN = ROOT / "tests" / "fixtures" / "archive_same_genome"  # a turn-taking run, read only
HALF_UNIT = 0.5 / ring.POSITION_SCALE  # the stored rounding


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    path = tmp_path_factory.mktemp("report_pce") / "run"
    evolve(path, config=tasks.config_from_dict(TINY), seed=0)
    assert main("report", [str(path), "--generations", "all"]) == 0
    return path


def report_numbers(run_folder) -> dict:
    return page.unpack(page.data_block((run_folder / "report.html").read_text()))


def decoded(deltas, length: float) -> np.ndarray:
    """Positions of the page's data, decoded as ring.js does: the running sum modulo the ring's length."""
    return np.mod(np.cumsum(deltas) / ring.POSITION_SCALE, length)


def reference_trials(run, generation: int) -> tuple[np.ndarray, trials.Starts]:
    """The best pair of one generation playing every trial on its own: positions [trials, steps, 2]."""
    params = run.config.pce
    a, b = run.elites(generation)
    start = trials.starts(params)
    with jax.enable_x64(True):
        pair = jax.vmap(dynamics.phenotype, in_axes=(0, None))(jnp.asarray(np.stack([a[0], b[0]])), params.agent)
        positions = [dynamics.trial(pair, jnp.asarray(start.agents[k]), jnp.asarray(start.objects[k]),
                                 jnp.asarray(start.reverse[k]), params) for k in range(params.trials.num_trials)]
        return np.asarray(jnp.stack(positions)), start


def ring_gap(p, q, length):
    d = np.abs(np.asarray(p) - np.asarray(q))
    return np.minimum(d, length - d)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_ring_players_trials_are_the_models(run_folder):
    run, numbers = open_run(run_folder), report_numbers(run_folder)
    params = run.config.pce
    env, T, L = params.env, params.trials.num_steps, params.env.length
    games, bits = numbers["games"], numbers["game"]["agent_bits"]
    assert numbers["task"] == "perceptual_crossing" and numbers["game"]["length"] == L
    assert games["generations"] == [int(g) for g in run.generations] and games["steps"] == T
    assert games["trials"] == [0, 1, 2]  # the default: the first 4, or all where there are fewer
    history = run.history()
    touching = 0
    for i, g in enumerate(games["generations"]):
        positions, start = reference_trials(run, g)
        pair = games["pairs"][i]
        # the pair's performance is what the evolution archived for it
        assert pair["performance"] == pytest.approx(history["pair_performance"][g], abs=1e-12)
        with jax.enable_x64(True):
            per_trial = np.asarray(performance.trial_performance(jnp.asarray(positions), params))
        np.testing.assert_allclose(pair["trial_performance"], per_trial, rtol=0, atol=1e-12)
        assert len(pair["trials"]) == 3
        for t in pair["trials"]:
            k = t["trial"]
            assert len(t["a"]) == len(t["b"]) == len(t["shadow_a"]) == len(t["shadow_b"]) == len(t["flags"]) == T
            assert t["objects"] == pytest.approx(start.objects[k].tolist(), abs=0.005 + 1e-9)
            assert t["reverse"] == start.reverse[k].tolist()
            assert t["performance"] == pair["trial_performance"][k] == pytest.approx(per_trial[k], abs=1e-12)
            for w, who in enumerate("ab"):
                pos = positions[k, :, w]
                assert ring_gap(decoded(t[who], L), pos, L).max() <= HALF_UNIT + 1e-9, (g, k, who)
                shadow = np.mod(pos - env.shadow_delta, L)  # where dynamics.touch looks for it
                assert ring_gap(decoded(t[f"shadow_{who}"], L), shadow, L).max() <= HALF_UNIT + 1e-9, (g, k, who)
            with jax.enable_x64(True):
                sensor = np.asarray(jax.vmap(dynamics.touch, in_axes=(0, None, None))(
                    jnp.asarray(positions[k]), jnp.asarray(start.objects[k]), env)).astype(int)
            flags = np.asarray(t["flags"])
            for w in range(2):
                mine = flags >> (w * bits)
                np.testing.assert_array_equal(mine & 1, sensor[:, w])  # the sensor the brain got
                np.testing.assert_array_equal((mine >> 1 & 7) > 0, sensor[:, w] > 0)  # and its causes
            touching += int(sensor.sum())
    assert touching > 0, "no agent of the tiny run ever touches anything: the touch checks check nothing"


def test_contacts_split_the_sensor_by_cause():
    env = tasks.config_from_dict(TINY).pce.env
    with jax.enable_x64(True):
        felt = lambda pos, objects: np.asarray(trace.contacts(jnp.asarray(pos), jnp.asarray(objects), env))
        # A at 10 and B at 13: bodies 3 apart; B's shadow at 13 - 75 + 300 = 238; object 0 (A's) at 9
        np.testing.assert_array_equal(felt([10.0, 13.0], [9.0, 100.0]), [[1, 0, 1], [1, 0, 0]])
        # A at 240 feels B's shadow (238), not B; across 0: B at 299 is 3 from A at 2
        np.testing.assert_array_equal(felt([240.0, 313.0 - 300], [0.0, 0.0]), [[0, 1, 0], [0, 0, 0]])
        np.testing.assert_array_equal(felt([2.0, 299.0], [150.0, 150.0])[:, 0], [1, 1])
        no_shadow = tasks.config_from_dict({**TINY, "pce": {**TINY["pce"], "env": {"no_shadow": True}}}).pce.env
        assert not np.asarray(trace.contacts(jnp.asarray([240.0, 13.0]), jnp.asarray([0.0, 0.0]), no_shadow)).any()


def test_trial_choice():
    params = tasks.config_from_dict(TINY).pce
    assert trace.trial_indices(None, params) == [0, 1, 2] and trace.trial_indices(None, params, default=2) == [0, 1]
    assert trace.trial_indices("all", params) == [0, 1, 2] and trace.trial_indices(" 2,0,2", params) == [0, 2]
    for text, words in (("3", "trial 3 does not exist"), ("-1", "trial -1"), ("a", "comma list"), ("", "comma list")):
        with pytest.raises(ConfigError, match=words):
            trace.trial_indices(text, params)


def test_the_report_is_one_offline_file_and_records_only_the_chosen_trials(run_folder, tmp_path):
    text = (run_folder / "report.html").read_text()
    assert (
        "src=" not in text and "href=" not in text and "http://" not in text.replace("http://www.w3.org/2000/svg", "")
    )
    assert "https://" not in text and "fetch(" not in text and 'id="ring"' in text
    out = tmp_path / "two.html"
    assert main("report", [str(run_folder), "--generations", "last", "--trials", "2,1", "--out", str(out)]) == 0
    numbers = page.unpack(page.data_block(out.read_text()))
    assert numbers["games"]["trials"] == [1, 2] and [t["trial"] for t in numbers["games"]["pairs"][0]["trials"]] == [
        1,
        2,
    ]
    assert len(numbers["games"]["pairs"][0]["trial_performance"]) == 3  # the pair's score is over every trial


def test_the_turn_taking_page_is_its_template_style_and_script_whole():
    tt = page.page({"games": {}}, "t")
    assert page.resource("player.js") in tt and page.resource("report.css") in tt and 'id="arena"' in tt
    assert "RingPlayer" not in tt and "ring.css" not in tt
    pce = page.page({"task": "perceptual_crossing"}, "t")
    plots = page.resource(page.PLOTS)
    assert plots in pce and "function linePlot" in plots and "class Player" not in pce and "class RingPlayer" in pce


def test_bad_inputs(run_folder, tmp_path, capsys):
    run = str(run_folder)
    out = ["--out", str(tmp_path / "r.html")]
    cases = [([run, "--steps", "100"], "--steps is a setting of the turn-taking games"),
             ([run, "--noise-seed", "3"], "--noise-seed is a setting of the turn-taking games"),
             ([run, "--trials", "3"], "trial 3 does not exist"),
             ([run, "--trials", "x"], "--trials must be 'all' or a comma list"),
             ([run, "--generations", "9"], "generation 9 is not archived"),
             ([str(TT_RUN), "--trials", "0"],
              "--trials is a setting of perceptual crossing runs")]
    for argv, words in cases:
        assert_refused(lambda a: main("report", a), argv + out, words, capsys, run_folder, tmp_path, TT_RUN)


# --- the page, in a browser --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def ring_page(browser, run_folder):
    with opened_report(browser, run_folder) as opened:
        yield opened


def picture(tab) -> str:
    return hashlib.sha256(tab.evaluate("document.getElementById('ring').toDataURL()").encode()).hexdigest()


@pytest.mark.slow
def test_the_ring_player_plays_the_models_trials(ring_page, run_folder):
    tab, errors = ring_page
    numbers, run = report_numbers(run_folder), open_run(run_folder)
    L, bits = numbers["game"]["length"], numbers["game"]["agent_bits"]
    assert tab.locator("#history figure").count() == len(numbers["history"]["plots"])
    assert tab.locator("#generation option").count() == len(run.generations) and tab.locator("#error").is_hidden()
    # a step where an agent's sensor is on, in the first generation it happens in
    i, j, s = next((i, j, int(np.nonzero(np.asarray(t["flags"]) & 1)[0][0]))
                   for i, p in enumerate(numbers["games"]["pairs"]) for j, t in enumerate(p["trials"])
                   if np.any(np.asarray(t["flags"]) & 1))
    g, trial = numbers["games"]["generations"][i], numbers["games"]["pairs"][i]["trials"][j]
    tab.select_option("#generation", str(g))
    tab.select_option("#trial", str(j))
    tab.fill("#time", str(s))
    positions, _ = reference_trials(run, g)
    pos = positions[trial["trial"], s]
    assert stat(tab, "step") == s and stat(tab, "touch-a") == 1
    assert stat(tab, "distance") == pytest.approx(ring_gap(pos[0], pos[1], L), abs=2 * HALF_UNIT + 1e-9)
    assert stat(tab, "touch-b") == (trial["flags"][s] >> bits) & 1
    assert stat(tab, "trial-performance") == trial["performance"]
    before = picture(tab)
    tab.click("#step")
    assert stat(tab, "step") == s + 1 and picture(tab) != before  # the agents moved (or the halo went)
    tab.click("#back")
    assert picture(tab) == before
    tab.click("#play")
    tab.wait_for_function(f"Number(document.getElementById('time').value) >= {numbers['games']['steps'] - 1}",
                          timeout=20_000)
    assert tab.inner_text("#play") == "play"  # it stopped at the last step
    assert errors == []
