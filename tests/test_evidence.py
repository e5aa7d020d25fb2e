"""The pooled section-4 evidence (`tt_jax.turn_taking.study.evidence`, scripts/evidence.py): its tests of order
and of
association on cases with known answers, the pooling on made-up rows, and the command on a tiny archive."""

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from conftest import assert_refused
from tt_jax.cli import main
from tt_jax.study import stats
from tt_jax.turn_taking.study import evidence

FIXTURE = Path(__file__).parent / "fixtures" / "archive_two_populations"


def test_one_sided_and_stratified_mann_whitney():
    low, high = [1, 2, 3, 4], [5, 6, 7, 8]
    r = evidence.one_sided_mann_whitney(low, high)
    assert r["auc"] == 1.0 and r["p"] < 0.02
    assert evidence.one_sided_mann_whitney(high, low)["p"] > 0.98  # the other direction
    # U = 16, E = 8, var = 4 * 4 * 9 / 12 = 12: z = (16 - 8 - 0.5) / sqrt(12)
    assert r["p"] == pytest.approx(0.5 * math.erfc((7.5 / math.sqrt(12)) / math.sqrt(2)))
    pooled = evidence.stratified_mann_whitney([(low, high), (low, high)])
    assert pooled["strata"] == 2 and pooled["p"] < r["p"]  # two seeds that agree say more than one
    assert math.isnan(evidence.stratified_mann_whitney([([], [1.0])])["p"])


def test_spearman_with_its_permutation_p():
    x = np.arange(12.0)
    assert stats.spearman(x, x ** 3, permutations=2000)["rho"] == pytest.approx(1.0)
    assert stats.spearman(x, x ** 3, permutations=2000)["p"] < 0.01
    assert stats.spearman(x, -x)["rho"] == pytest.approx(-1.0)
    noise = np.random.default_rng(0).permutation(12).astype(float)
    assert stats.spearman(x, noise, permutations=2000)["p"] > 0.05


def _row(g, label, lam, cv=0.1, **extra):
    row = dict(
        generation=g,
        label=label,
        lyapunov=lam,
        interval_cv=cv,
        area=1e4 if label == "regular" else 1e5,
        noise_induced=False,
        critical_noise=None,
        noise_free_turn_taking=label != "no turn-taking",
        trail_centre_shift=1.0 if label == "regular" else 50.0,
        skill_a=0.1,
        skill_b=-0.2,
        skill_const_a=0.0,
        skill_const_b=0.0,
        predicts=False,
        switch_ratio=None,
        persistence_switch_ratio=None,
        adaptability_a=g / 1000,
        adaptability_b=g / 1000,
    )
    row.update(extra)
    return row


def test_pooling_counts_labels_and_tests_the_papers_order():
    seeds = {
        s: [_row(g, "regular", 0.001) for g in (0, 100, 200)]
        + [_row(g, "chaotic", 0.05, cv=0.6) for g in (300, 400, 500)]
        + [_row(600, "no turn-taking", 0.0, noise_induced=True, critical_noise=0.06, noise_free_turn_taking=False)]
        for s in range(3)
    }
    out = evidence.pool(seeds)
    assert out["labels"]["pairs"] == 21 and out["labels"]["turn_taking"]["k"] == 18
    assert out["labels"]["chaotic_among_turn_taking"]["k"] == 9
    assert out["per_seed"][0]["order"]["auc"] == 1.0 and out["order"]["p"] < 0.01
    assert out["order_by_cv"]["pooled"]["p"] < 0.01  # periodic exchanges (CV 0.1) come first here too
    assert out["noise_trails"]["chaotic_further"]["p"] < 0.01
    assert (
        out["area_by_label"]["chaotic_roams_more"]["p"] < 0.01 and out["area_by_label"]["lambda_with_area"]["rho"] > 0.8
    )
    assert out["noise_induced"]["among_all"]["k"] == 3 and out["noise_induced"]["critical_noise"]["median"] == 0.06
    default = [r for r in out["threshold_sweep"]["rows"] if r["threshold"] == 0.01][0]
    assert default["changed_from_default"] == 0 and default["agreement_with_cv"]["fraction"] == 1.0
    assert default["order_p"] == pytest.approx(out["order"]["p"])  # the default threshold's test is the order test
    assert [r for r in out["threshold_sweep"]["rows"] if r["threshold"] == 0.1][0]["changed_from_default"] == 9
    assert out["adaptability"]["seeds_rising"]["positive"] == 3
    lo, hi = out["labels"]["turn_taking"]["ci95"]
    assert lo < 18 / 21 < hi


@pytest.mark.slow  # the whole command, every analysis compiled for its shapes: the fast loop's slowest test. Its
# parts run in the fast loop: pool() above, measure/pool_perturbations in test_science_paths.py, the analyses in
# test_analysis.py and test_lyapunov.py, default_generations below
def test_the_command_measures_pools_reuses_and_refuses_bad_input(tmp_path, capsys):
    out = tmp_path / "ev"
    argv = [str(FIXTURE), "--out", str(out), "--generations", "all", "--steps", "60", "--transient", "10",
            "--finite-time", "20-60", "--noise-repeats", "2"]
    assert main("evidence", argv) == 0
    rows = json.loads((out / "seed3.json").read_text())["pairs"]
    assert [r["generation"] for r in rows] == list(range(6))
    assert {"label", "lyapunov", "lambda_a_given_b_ft", "skill_a", "noise_induced", "adaptability_b"} <= set(rows[0])
    pooled = json.loads((out / "evidence.json").read_text())
    assert pooled["pair_level"]["labels"]["pairs"] == 6 and (out / "labels.png").exists()
    supplement = json.loads((out / "seed3.json").read_text())["supplement"]
    assert len(supplement["pairs"]) == 6 and all(len(p["labels_rounding"]) == 4 for p in supplement["pairs"])
    assert len(supplement["coupling"]["turn_taking"]) == 6
    names = [c["name"] for c in pooled["claims"]]
    assert {"regular_before_chaotic", "chaotic_more_adaptable", "noise_induced_turn_taking"} <= set(names)
    assert not any("verdict" in c for c in pooled["claims"]) and "confirmatory" in pooled["verdicts"]
    assert all(c["k"] + c["against"] == c["n"] for c in pooled["claims"] if not c.get("not_measured"))
    capsys.readouterr()
    assert main("evidence", argv) == 0 and "reused" in capsys.readouterr().out  # same options: kept
    twin = tmp_path / "twin"
    shutil.copytree(FIXTURE, twin)
    assert_refused(
        lambda a: main("evidence", a), [str(FIXTURE), str(twin), "--out", str(out)], "same seed", capsys, out
    )
    assert_refused(lambda a: main("evidence", a), [str(FIXTURE), "--out", str(out), "--steps", "60", "--finite-time",
                                                   "50-100"], "--finite-time", capsys, out)
    assert_refused(lambda a: main("evidence", a), [str(tmp_path / "none"), "--out", str(out)], "does not exist",
                   capsys, out)


def test_without_generations_the_command_takes_what_a_short_run_has():
    """Every 100th generation from 0 to the run's last: a 6-generation run gives [0], and the spec parses."""
    from tt_jax.cli.evidence import default_generations
    from tt_jax.run.archive import open_run
    from tt_jax.run import select

    run = open_run(FIXTURE)
    assert default_generations(run) == "0-5:100" and select.parse_generations(default_generations(run), run) == [0]
