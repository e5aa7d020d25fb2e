"""Population structures compared on like quantities (tt_jax.analysis.structures, scripts/structures.py)."""

import json
from pathlib import Path

import numpy as np
import pytest

from tt_jax.analysis import structures
from tt_jax.cli import main

FIXTURES = Path(__file__).parent / "fixtures"


def test_within_and_between_are_mean_distances():
    a = np.array([[0.0, 0.0], [3.0, 4.0], [6.0, 8.0]])
    b = np.array([[0.0, 0.0]])
    assert structures.within(a) == pytest.approx((5 + 10 + 5) / 3)
    assert structures.between(a, b) == pytest.approx((0 + 5 + 10) / 3)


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
    assert two["genotypic"]["within"] == pytest.approx((two["genotypic"]["within_a"] + two["genotypic"]["within_b"]) / 2)
    for group in result["structures"].values():
        for r in group["runs"]:
            s = r["self_turn_taking"]
            assert 0 <= s["relatives"] <= 1 and s["relatives_games"] == 2 * 2 * 2  # 2 generations x E x E
            assert s["others_games"] == 0  # one run per structure: no other lineage
    assert "one_population_less_genotypic_diversity" in result["tests"]
    assert (out / "structures.png").exists() and result["options"]["runs"] == runs
    # one run per structure: a Mann-Whitney of 1 against 1 cannot be below 0.05, so no verdict can be reproduced
    for key, test in result["tests"].items():
        assert test["verdict"] in ("partly", "not reproduced", "not tested"), key
    page = (out / "structures.md").read_text()
    assert "| one population | 1 |" in page and "one population less genotypic diversity than two populations" in page
    capsys.readouterr()
    assert main("structures", [str(tmp_path / "none"), "--out", str(out)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
