"""The calibration's scoring of a run by windows: turn-taking and prediction of the sampled best pairs."""

from pathlib import Path

import numpy as np

from tt_jax.turn_taking.analysis import calibration, prediction, targets
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.config import Config

PAIRS = np.load(Path(__file__).parent / "fixtures" / "turn_taking_pairs.npz")


class PairsAsRun:
    """A stand-in run whose best pair of generation g is the fixture's pair g (5 of the 7 take turns)."""

    config = Config()
    generations = np.arange(len(PAIRS["a"]))

    def best_pair(self, g):  # it holds the best pairs alone: no elites to answer for
        return PAIRS["a"][g], PAIRS["b"][g]


def test_windows_count_turn_taking_and_prediction_of_the_sampled_pairs():
    rows = calibration.score_windows(PairsAsRun(), window=7, every=1, steps=1000, batch=4)
    assert len(rows) == 1 and rows[0]["end"] == 7 and rows[0]["pairs"] == 7
    assert rows[0]["turn_taking"] == np.mean(targets.takes_turns(PAIRS["switches"], PAIRS["turn_share_a"]))
    assert rows[0]["turn_taking"] == 5 / 7
    # both agents' skills against persistence, as prediction.skill gives them on one pair's game
    import jax
    trace = replay.play_pairs(PAIRS["a"][:1], PAIRS["b"][:1], jax.random.split(jax.random.PRNGKey(0), 1),
                              np.zeros(1, np.float32), Config(), 1000, record=True)
    skill = prediction.skill(np.asarray(trace.prediction_a), np.asarray(trace.inputs_a))["persistence"]["all"][0]
    every = calibration.score_windows(PairsAsRun(), window=1, every=1, steps=1000, batch=4)
    assert every[0]["median_skill_a"] == skill
    assert [r["both"] for r in every] == [float(r["turn_taking"] and r["both_predict"]) for r in every]
    assert calibration.meets_target(every, last_generations=2) == (np.mean([r["both"] for r in every[-2:]]) >= 0.5)
    # a run extended past its screening length scores as it was screened: its first generations only
    assert calibration.score_windows(PairsAsRun(), window=1, every=1, steps=1000, batch=4, generations=4) == every[:4]


def test_the_command_scores_every_run_of_a_sweep_folder_and_refuses_a_missing_one(tmp_path, capsys):
    import json
    import shutil

    from tt_jax.cli import main

    sweep = tmp_path / "sweep"
    shutil.copytree(Path(__file__).parent / "fixtures" / "archive_two_populations", sweep / "variant_a" / "seed3")
    assert main("sweep_windows", [str(sweep), "--out", str(tmp_path / "out"), "--window", "2", "--every", "1",
                                  "--steps", "30"]) == 0
    result = json.loads((tmp_path / "out" / "sweep_windows.json").read_text())
    assert [r["variant"] for r in result["runs"]] == ["variant_a"] and len(result["runs"][0]["windows"]) == 3
    summary = result["variants"]["variant_a"]
    assert summary["runs"] == 1 and summary["seeds"] == [3]
    assert summary["runs_meeting_target"] == int(result["runs"][0]["meets_target"])
    assert summary["runs_meeting_target"] == 0 and summary["verdict"] == "inconclusive (too few seeds)"  # one run
    assert summary["last_2000_both"] == [np.mean([w["both"] for w in result["runs"][0]["windows"][-4:]])]
    assert (tmp_path / "out" / "sweep_windows.png").exists()
    assert main("sweep_windows", [str(sweep), "--out", str(tmp_path / "cut"), "--window", "2", "--every", "1",
                                  "--steps", "30", "--generations", "4"]) == 0
    cut = json.loads((tmp_path / "cut" / "sweep_windows.json").read_text())
    assert cut["runs"][0]["generations"] == 4 and cut["runs"][0]["windows"] == result["runs"][0]["windows"][:2]
    capsys.readouterr()
    assert main("sweep_windows", [str(sweep), "--out", str(tmp_path / "long"), "--generations", "99"]) == 2
    assert "has 6 of the 99 generations asked" in capsys.readouterr().err and not (tmp_path / "long").exists()
    assert main("sweep_windows", [str(tmp_path / "none"), "--out", str(tmp_path / "out")]) == 2
    assert "no sweep folder" in capsys.readouterr().err


def test_the_wrap_share_is_the_error_at_the_bearings_jumps():
    T = 12
    targets = np.full((T, 3), 0.5)
    targets[:, 0] = np.linspace(0.90, 0.99, T)
    targets[7:, 0] -= 0.95  # the bearing wraps between steps 6 and 7: y1 jumps from ~0.96 to ~0.02
    # entry t of a prediction series is scored against entry t of the targets (both from step 2: prediction.scored)
    unchanged = np.roll(targets, 1, axis=0)  # predicting "no change": persistence itself
    share = prediction.wrap_error_share(unchanged, targets)
    truth, now = targets[2:, 0], targets[1:-1, 0]
    expected = (truth[5] - now[5]) ** 2 / np.sum((truth - now) ** 2)  # the scored step whose target is step 7
    assert share["steps"] == 1 / (T - 2) and np.isclose(share["persistence"], expected) and share["persistence"] > 0.99
    assert np.isclose(share["agent"], share["persistence"])  # the same forecast, the same share
    # a perfect predictor errs nowhere: no error has no share at the wrap (undefined, not 0)
    assert np.isnan(prediction.wrap_error_share(targets, targets)["agent"])


def test_the_late_pairs_are_split_by_turn_taking():
    gens = np.arange(0, 100, 10)
    takes = gens % 20 == 0
    samples = dict(generation=gens, last=100, takes_turns=takes,
                   **{f"neuron_skill_{w}": np.where(takes[:, None], [0.1, 0.2, 0.3], [-1.0, -2.0, -3.0]) for w in "ab"},
                   **{f"wrap_share_{w}": np.where(takes, 0.6, 0.1) for w in "ab"},
                   **{f"wrap_share_persistence_{w}": np.where(takes, 0.9, 0.2) for w in "ab"})
    late = calibration.late_by_turn_taking(samples, last_generations=50)  # generations 50-90: 60 and 80 take turns
    assert late["turn_taking"]["pairs"] == 2 and late["not_turn_taking"]["pairs"] == 3
    assert late["turn_taking"]["median_neuron_skill_a"] == [0.1, 0.2, 0.3]
    assert late["not_turn_taking"]["median_wrap_share_persistence_b"] == 0.2


def test_a_variants_verdict_counts_its_seeds_meeting_the_target():
    """By the decision rule a variant is a family of one: 4 seeds can never decide (n_min = 6), 6 of 6 can."""
    late = {g: {"pairs": 0} for g in ("turn_taking", "not_turn_taking")}
    window = dict(turn_taking=1.0, both_predict=1.0, both=1.0)
    runs = lambda met, seeds=4: [dict(variant="v", seed=s, meets_target=s < met, windows=[window] * 4, late=late)
                                 for s in range(seeds)]
    verdict = lambda met, seeds=4: calibration.by_variant(runs(met, seeds))["v"]["verdict"]
    assert {verdict(m) for m in range(5)} == {"inconclusive (too few seeds)"}
    assert verdict(6, seeds=6) == "reproduced" and verdict(0, seeds=6) == "contradicted"
