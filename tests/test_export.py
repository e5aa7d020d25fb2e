"""The compact export (`tt_jax.run.export`): the same answers as the run folder for the generations it keeps,
opened by every analysis, and the same one-line errors."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from conftest import assert_refused, snapshot
from tt_jax.analysis import common
from tt_jax.cli import main
from tt_jax.run.archive import ArchiveError, open_run
from tt_jax.run.export import Export, write_export

FIXTURE = Path(__file__).parent / "fixtures" / "archive_two_populations"  # 6 generations, 2 elites


@pytest.fixture
def exported(tmp_path):
    write_export(open_run(FIXTURE), tmp_path / "export", best_every=2, elites_every=4, source="runs/fixture")
    return tmp_path / "export"


def test_the_export_answers_as_the_run_does_for_the_generations_it_keeps(exported):
    run, export = open_run(FIXTURE), open_run(exported)
    assert isinstance(export, Export) and export.seed == run.seed and export.config == run.config
    assert export.generations.tolist() == [0, 2, 4, 5]  # every 2nd and every 4th, each with the last
    for g in (0, 4, 5):  # all elites and fitness values kept
        for got, want in zip(export.elites(g) + export.fitness(g), run.elites(g) + run.fitness(g)):
            np.testing.assert_array_equal(got, want)
    a, b = export.elites(2)  # the best pair only
    assert a.shape == (1, run.elites(2)[0].shape[1])
    np.testing.assert_array_equal(a[0], run.elites(2)[0][0])
    np.testing.assert_array_equal(b[0], run.elites(2)[1][0])
    assert export.fitness(2)[0][0] == run.fitness(2)[0][0]
    ours, theirs = export.history(), run.history()
    assert list(ours) == list(theirs)
    for name in theirs:  # float32 precision is kept exactly
        np.testing.assert_array_equal(np.float32(ours[name]), np.float32(theirs[name]))
    assert export.info["source"] == "runs/fixture"  # the path as the user gave it


def test_generations_are_chosen_among_those_kept_and_others_refused_in_one_line(exported):
    export = open_run(exported)
    assert common.parse_generations("all", export) == [0, 2, 4, 5]
    assert common.parse_generations("last", export) == [5]
    assert common.parse_generations("every:2", export) == [0, 5]
    assert common.parse_generations("0-4:2", export) == [0, 2, 4]
    with pytest.raises(ArchiveError, match="generation 3 is not in the export .* every 2 generations"):
        common.parse_generations("3", export)
    with pytest.raises(ArchiveError, match="resume the run folder runs/fixture"):
        export.population()


def test_an_analysis_reads_the_export_as_it_reads_the_run(exported, tmp_path, capsys):
    import json

    for source, out in ((FIXTURE, tmp_path / "from_run"), (exported, tmp_path / "from_export")):
        assert main("trails", [str(source), "--generations", "4,5", "--steps", "60", "--out", str(out)]) == 0
    capsys.readouterr()
    from_run = json.loads((tmp_path / "from_run" / "trails.json").read_text())
    from_export = json.loads((tmp_path / "from_export" / "trails.json").read_text())
    assert from_run["noise_free"] == from_export["noise_free"] and from_run["noisy"] == from_export["noisy"]


def test_bad_exports_are_refused_in_one_line_and_nothing_is_lost(exported, tmp_path, capsys):
    export = lambda argv: main("export", argv)
    other = tmp_path / "notes"
    other.mkdir()
    (other / "mine.txt").write_text("keep me")
    assert_refused(export, [str(FIXTURE), "--out", str(other)], "is not an export", capsys, other)
    assert_refused(export, [str(FIXTURE), "--out", str(exported)], "--overwrite", capsys, exported)
    assert_refused(export, [str(exported), "--out", str(tmp_path / "x")], "already an export", capsys, exported)
    assert_refused(export, [str(tmp_path / "missing"), "--out", str(tmp_path / "y")], "does not exist", capsys, tmp_path)
    assert export([str(FIXTURE), "--out", str(exported), "--overwrite", "--best-every", "3"]) == 0
    assert open_run(exported).generations.tolist() == [0, 3, 5]  # elites every 100 (the default): 0 and the last
    capsys.readouterr()
    # a damaged export: one line, from the loader every analysis uses
    (exported / "best_pairs.npz").write_bytes(b"garbage")
    with pytest.raises(ArchiveError, match="not a readable tt-jax export"):
        open_run(exported)
    assert_refused(lambda argv: main("trails", argv), [str(exported), "--out", str(tmp_path / "t")],
                   "not a readable tt-jax export", capsys, exported)
