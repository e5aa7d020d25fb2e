"""Population structures compared on like quantities (tt_jax.turn_taking.analysis.structures, scripts/structures.py)."""

import json
from pathlib import Path

import numpy as np
import pytest

from tt_jax.cli import main
from tt_jax.run.archive import ArchiveError, open_run
from tt_jax.turn_taking.analysis import diversity, structures

FIXTURES = Path(__file__).parent / "fixtures"


def test_within_and_between_are_mean_distances():
    a = np.array([[0.0, 0.0], [3.0, 4.0], [6.0, 8.0]])
    b = np.array([[0.0, 0.0]])
    assert structures.within(a) == pytest.approx((5 + 10 + 5) / 3)
    assert structures.between(a, b) == pytest.approx((0 + 5 + 10) / 3)
    for one in (b, b[:0]):  # one genome has no diversity to measure: refused, never 0
        with pytest.raises(ValueError, match="at least 2 rows"):
            structures.within(one)


def test_an_undefined_descriptor_is_left_out_of_the_distance_not_read_as_0():
    """The interval CV of a pair with fewer than 3 switches is nan: the distances of the pairs that lack it are
    over the other features, scaled to all of them (as sklearn's nan_euclidean_distances); it used to be 0, a
    perfectly periodic exchange."""
    x = np.array([[0.0, 0.0, 1.0], [3.0, 4.0, np.nan], [0.0, 0.0, 3.0]])
    d01 = np.sqrt(25 * 3 / 2)  # features 0 and 1 only, scaled by sqrt(3 / 2)
    assert diversity.mean_pairwise_distance(x) == pytest.approx((d01 + d01 + 2.0) / 3)
    assert diversity.mean_pairwise_distance(x[[0, 2]]) == pytest.approx(2.0)  # no nan: the Euclidean distance
    with pytest.raises(ValueError, match="share no defined feature"):
        diversity.mean_pairwise_distance(np.array([[np.nan, 1.0], [2.0, np.nan]]))
    d = np.array([[1.0, 2.0, np.nan, 3.0, 0.5], [2.0, 2.0, 0.1, 3.0, 0.5]])
    assert diversity.undefined_cv(d) == 1
    scale = diversity.common_scale([d, d])  # nan left out; a descriptor that never varies gets 1
    assert scale.tolist() == [0.5, 1.0, 1.0, 1.0, 1.0]


def test_genotypic_diversity_is_the_mean_over_evolved_generations_with_generation_0_apart():
    run = open_run(FIXTURES / "archive_two_populations")  # 6 generations, 2 elites
    result = structures.genotypic(run, [0, 1, 3, 5])
    rows = result["per_generation"]
    assert [r["generation"] for r in rows] == [1, 3, 5] and result["generation_0"]["generation"] == 0
    for r in rows:  # each row from the elites of its own generation, 2 genomes each
        a, b = run.elites(r["generation"])
        assert r["elites"] == 2 and r["within_a"] == pytest.approx(np.linalg.norm(a[0] - a[1]))
        assert r["within"] == pytest.approx((r["within_a"] + r["within_b"]) / 2)
    assert result["within"] == pytest.approx(np.mean([r["within"] for r in rows]))
    assert result["between"] == pytest.approx(np.mean([r["between"] for r in rows]))
    # no generation >= 1,000 in a 6-generation run: the robustness reading is undefined, and says so
    assert result["within_median_late"] is None and result["late_generations"] == 0
    with pytest.raises(ArchiveError, match="no generation after 0"):
        structures.genotypic(run, [0])
    one = structures.genotypic(open_run(FIXTURES / "archive_one_population"), [2, 4])
    assert one["within_b"] is None and one["between"] is None and one["within"] == one["within_a"]
    assert one["generation_0"] is None  # not sampled


def test_the_robustness_reading_is_the_median_over_late_generations(monkeypatch):
    run = open_run(FIXTURES / "archive_two_populations")
    monkeypatch.setattr(structures, "LATE", 3)
    result = structures.genotypic(run, [1, 2, 3, 4, 5])
    late = [r["within"] for r in result["per_generation"] if r["generation"] >= 3]
    assert result["late_generations"] == 3 and result["within_median_late"] == pytest.approx(np.median(late))


def test_the_page_counts_the_runs_behind_a_median():
    assert structures.median_text([1.0, 2.0, 3.0]) == "2"
    assert structures.median_text([1.0, None, 3.0, float("nan")]) == "2 (2 of 4 runs)"  # never dropped silently
    assert structures.median_text([None, None]) == "–"


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_command_measures_each_structure_on_like_quantities(tmp_path, capsys):
    runs = [str(FIXTURES / f"archive_{s}") for s in ("two_populations", "one_population", "same_genome")]
    out = tmp_path / "st"
    assert main("structures", [*runs, "--out", str(out), "--generations", "all", "--self-generations", "0,5",
                               "--steps", "30"]) == 0
    result = json.loads((out / "structures.json").read_text())
    assert set(result["structures"]) == {"two_populations", "one_population", "same_genome"}
    one = result["structures"]["one_population"]["runs"][0]["genotypic"]
    assert one["within_b"] is None and one["between"] is None  # one population: B is A, one number
    two = result["structures"]["two_populations"]["runs"][0]
    assert two["genotypic"]["within_b"] is not None and two["genotypic"]["between"] > 0
    assert two["genotypic"]["within"] == pytest.approx(
        (two["genotypic"]["within_a"] + two["genotypic"]["within_b"]) / 2
    )
    for group in result["structures"].values():  # every row from 2 elites, generation 0 apart
        for r in group["runs"]:
            g = r["genotypic"]
            assert [row["generation"] for row in g["per_generation"]] == [1, 2, 3, 4, 5]
            assert all(row["elites"] == 2 for row in g["per_generation"]) and g["generation_0"]["generation"] == 0
            assert g["within"] == pytest.approx(np.mean([row["within"] for row in g["per_generation"]]))
            assert r["noisy_last"]["generations"] == 6  # all of a run shorter than 2,000 generations, said so
    for group in result["structures"].values():
        for r in group["runs"]:
            s = r["self_turn_taking"]
            assert 0 <= s["relatives"] <= 1 and s["relatives_games"] == 2 * 2 * 2  # 2 generations x E x E
            assert s["others_games"] == 0  # one run per structure: no other lineage
    assert "one_population_less_genotypic_diversity" in result["tests"]
    assert (out / "structures.png").exists() and result["options"]["runs"] == runs
    # one run per structure: a Mann-Whitney of 1 against 1 cannot be below 0.05, so no claim can be decided
    for key, test in result["tests"].items():
        assert test["verdict"] == "inconclusive (too few seeds)", key
    # --rescore decides the claims again from the JSON alone, and only for the runs it was measured on
    assert main("structures", [*runs, "--out", str(out), "--rescore"]) == 0
    assert json.loads((out / "structures.json").read_text())["tests"].keys() == result["tests"].keys()
    assert main("structures", [*runs[:1], "--out", str(out), "--rescore"]) == 2
    page = (out / "structures.md").read_text()
    assert "| one population | 1 |" in page and "one population less genotypic diversity than two populations" in page
    capsys.readouterr()
    assert main("structures", [str(tmp_path / "none"), "--out", str(out)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
