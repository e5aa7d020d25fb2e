"""The compact export (`tt_jax.run.export`): the same answers as the run folder for the generations it keeps,
opened by every analysis, and the same one-line errors."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from conftest import assert_refused
from tt_jax.cli import main
from tt_jax.run.archive import ArchiveError, open_run
from tt_jax.run.export import Export, write_export
from tt_jax.run import select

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
    a, b = export.best_pair(2)  # the best pair only
    np.testing.assert_array_equal(a, run.elites(2)[0][0])
    np.testing.assert_array_equal(b, run.elites(2)[1][0])
    assert export.best_fitness(2) == (run.fitness(2)[0][0], run.fitness(2)[1][0])
    for g in (0, 4, 5):  # the best pair of a generation whose elites are kept is their first
        np.testing.assert_array_equal(export.best_pair(g)[0], run.best_pair(g)[0])
    ours, theirs = export.history(), run.history()
    assert list(ours) == list(theirs)
    for name in theirs:  # float32 precision is kept exactly
        np.testing.assert_array_equal(np.float32(ours[name]), np.float32(theirs[name]))
    assert export.info["source"] == "runs/fixture"  # the path as the user gave it


def test_generations_are_chosen_among_those_kept_and_others_refused_in_one_line(exported):
    export = open_run(exported)
    assert select.parse_generations("all", export) == [0, 2, 4, 5]
    assert select.parse_generations("last", export) == [5]
    assert select.parse_generations("spread:2", export) == [0, 5]  # 2 evenly spaced, first and last included
    assert select.parse_generations("spread:9", export) == [0, 2, 4, 5]
    assert select.parse_generations("step:4", export) == [0, 4]  # every 4th: the kept multiples of 4
    assert select.parse_generations("step:2", export) == [0, 2, 4]
    assert select.parse_generations("0-4:2", export) == [0, 2, 4]
    for old in ("every:2", "every:100"):  # it read as step:K but meant spread:K: refused, naming both
        with pytest.raises(ArchiveError, match="no longer accepted.*step:S.*spread:K"):
            select.parse_generations(old, export)
    for bad in ("step:0", "spread:0", "step:x"):
        with pytest.raises(ArchiveError, match="expected 'last', 'all', 'step:S', 'spread:K'"):
            select.parse_generations(bad, export)
    with pytest.raises(ArchiveError, match="generation 3 is not in the export .* every 2 generations"):
        select.parse_generations("3", export)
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
    assert_refused(
        export, [str(tmp_path / "missing"), "--out", str(tmp_path / "y")], "does not exist", capsys, tmp_path
    )
    assert export([str(FIXTURE), "--out", str(exported), "--overwrite", "--best-every", "3"]) == 0
    assert open_run(exported).generations.tolist() == [0, 3, 5]  # elites every 100 (the default): 0 and the last
    capsys.readouterr()
    # a damaged export: one line, from the loader every analysis uses
    (exported / "best_pairs.npz").write_bytes(b"garbage")
    with pytest.raises(ArchiveError, match="not a readable tt-jax export"):
        open_run(exported)
    assert_refused(lambda argv: main("trails", argv), [str(exported), "--out", str(tmp_path / "t")],
                   "not a readable tt-jax export", capsys, exported)


def test_the_export_refuses_the_elites_and_fitness_it_does_not_keep(exported):
    """At a generation whose best pair alone is kept, elites and fitness are refused in one line naming the
    generations that keep them; they used to come back as the best pair, one genome per population, and a
    diversity of it was 0."""
    run, export = open_run(FIXTURE), open_run(exported)
    assert export.elite_generations.tolist() == [0, 4, 5] and export.best_pair_generations.tolist() == [0, 2, 4, 5]
    assert run.elite_generations.tolist() == run.best_pair_generations.tolist() == list(range(6))
    for read in (export.elites, export.fitness, export.check_elites):
        with pytest.raises(ArchiveError, match="generation 2 of the export .* keeps only the best pair.*"
                                               "generations 0, 4, 5 .*step:4.*runs/fixture"):
            read(2)
    with pytest.raises(ArchiveError, match="generation 3 is not in the export"):
        export.best_pair(3)
    assert select.elite_generations([0, 4, 5], export) == [0, 4, 5]
    with pytest.raises(ArchiveError, match="generation 2 .* keeps only the best pair"):
        select.elite_generations([0, 2], export)
    assert select.elite_generations([1, 2, 3], run) == [1, 2, 3]  # a run folder keeps every generation's


def test_the_best_pair_of_an_elite_generation_the_best_pairs_skip(tmp_path):
    """best_every 3, elites_every 4: generation 4 is kept in elites.npz only; its best pair is their first."""
    run = open_run(FIXTURE)
    write_export(run, tmp_path / "e", best_every=3, elites_every=4)
    export = open_run(tmp_path / "e")
    assert export.generations.tolist() == [0, 3, 4, 5]
    for g in (0, 3, 4, 5):
        for got, want in zip(export.best_pair(g), run.best_pair(g)):
            np.testing.assert_array_equal(got, want)
        assert export.best_fitness(g) == run.best_fitness(g)
    np.testing.assert_array_equal(select.best_pairs(export, [3, 4])[1], select.best_pairs(run, [3, 4])[1])


def test_a_metrics_file_cut_short_is_refused_not_read_as_a_shorter_run(exported, tmp_path):
    path = exported / "metrics.jsonl"
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:4]))
    with pytest.raises(ArchiveError, match="metrics.jsonl holds 4 generations' lines, not the 6"):
        open_run(exported).history()
    folder = tmp_path / "run"
    shutil.copytree(FIXTURE, folder)
    path = folder / "metrics.jsonl"
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:3]))
    with pytest.raises(ArchiveError, match="holds 3 generations' lines for the 6 archived generations.*--resume"):
        open_run(folder).history()


def test_a_measure_of_the_elites_reads_the_elites_asked_for(exported, capsys):
    """The structures' bug, as a test: genotypic diversity of an export at the generations that keep the elites
    equals the mean pairwise distance of exactly those elites, and a generation that keeps only the best pair is
    refused (by the analysis and by its command) instead of measured as 0."""
    from tt_jax.turn_taking.analysis import structures

    export = open_run(exported)
    gens = select.parse_generations("step:4", export)
    result = structures.genotypic(export, gens)
    assert [r["generation"] for r in result["per_generation"]] == [4]  # generation 0 is reported apart
    a, b = export.elites(4)
    pairwise = lambda x: np.mean([np.linalg.norm(x[i] - x[j]) for i in range(len(x)) for j in range(i + 1, len(x))])
    row = result["per_generation"][0]
    assert (
        row["elites"] == 2
        and row["within_a"] == pytest.approx(pairwise(a))
        and row["within_b"] == pytest.approx(pairwise(b))
    )
    assert result["within"] == pytest.approx((pairwise(a) + pairwise(b)) / 2) and result["within"] > 0
    assert result["generation_0"]["within_a"] == pytest.approx(pairwise(export.elites(0)[0]))
    with pytest.raises(ArchiveError, match="keeps only the best pair"):
        structures.genotypic(export, select.parse_generations("all", export))
    assert_refused(lambda argv: main("structures", argv), [str(exported), "--out", str(exported / "st"),
                                                           "--generations", "spread:4"],
                   "generation 2 of the export", capsys, exported)
