import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from tt_jax.run import archive
from tt_jax.run.archive import ArchiveError
from tt_jax.run.evolve import evolve
from tt_jax.turn_taking.model import network

from conftest import damage_step, ORBAX_LEFTOVER, tiny_config


def contents(path):
    """Everything a run archives, as plain data: what 'the same archive' means."""
    run = archive.open_run(path)
    data = {"config": run.config.to_dict(), "seed": run.seed, "generations": run.generations.tolist()}
    for g in run.generations:
        data[f"elites{g}"] = [x.tolist() for x in run.elites(g)]
        data[f"fitness{g}"] = [x.tolist() for x in run.fitness(g)]
    data["population"] = [x.tolist() for x in run.population()]
    data["metrics"] = (path / "metrics.jsonl").read_bytes()
    return data


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted 10-generation run."""
    path = tmp_path_factory.mktemp("ref") / "run"
    result = evolve(path, config=tiny_config(generations=10), seed=3)
    assert result.generations == 10 and result.evaluator_traces == 1
    return path


def test_open_run_api(reference):
    run = archive.open_run(reference)
    config = tiny_config(generations=10)
    assert run.config == config and run.seed == 3
    assert run.generations.tolist() == list(range(10))
    D = network.genome_size(config.network)
    elites_a, elites_b = run.elites(7)
    assert elites_a.shape == (2, D) and elites_b.shape == (2, D) and elites_a.dtype == np.float32
    fit_a, fit_b = run.fitness(7)
    assert fit_a.shape == (4,) and np.all(np.diff(fit_a) <= 0) and np.all(np.diff(fit_b) <= 0)
    history = run.history()
    assert history["generation"].tolist() == list(range(10))
    np.testing.assert_allclose(history["best_fitness_a"], [run.fitness(g)[0][0] for g in range(10)], rtol=1e-6)
    assert {"pair_turn_performance", "pair_switches", "turn_performance_a"} <= set(history)
    lines = (reference / "metrics.jsonl").read_text().splitlines()
    assert len(lines) == 10 and json.loads(lines[3])["generation"] == 3
    assert run.steps == [4, 8, 10]


def test_elites_survive_into_the_next_population(reference):
    run = archive.open_run(reference)
    pop_a, pop_b = run.population()  # the population generation 10 would evaluate
    elites_a, elites_b = run.elites(9)
    np.testing.assert_array_equal(pop_a[:2], elites_a)
    np.testing.assert_array_equal(pop_b[:2], elites_b)


def test_same_seed_same_archive(reference, tmp_path):
    evolve(tmp_path / "again", config=tiny_config(generations=10), seed=3)
    assert contents(tmp_path / "again") == contents(reference)
    evolve(tmp_path / "other", config=tiny_config(generations=10), seed=4)
    assert contents(tmp_path / "other")["elites9"] != contents(reference)["elites9"]


def test_resume_after_a_clean_stop_gives_the_same_archive(reference, tmp_path):
    path = tmp_path / "run"
    evolve(path, config=tiny_config(generations=5), seed=3)  # stops mid-chunk: steps 4, 5
    result = evolve(path, resume=True, generations=10)
    assert result.generations == 10
    assert contents(path) == contents(reference)


def test_resume_after_a_crash_gives_the_same_archive(reference, tmp_path):
    path = tmp_path / "run"
    shutil.copytree(reference, path)
    # a crash at generation 9: the last step (10) never landed, and nor did its metrics lines
    shutil.rmtree(path / "steps" / "10")
    lines = (path / "metrics.jsonl").read_text().splitlines(keepends=True)
    (path / "metrics.jsonl").write_text("".join(lines[:6]))  # even fewer lines than step 8 covers
    assert archive.open_run(path).generations.tolist() == list(range(8))
    evolve(path, resume=True)
    assert contents(path) == contents(reference)


def test_unarchived_generation_and_missing_folder(reference, tmp_path):
    run = archive.open_run(reference)
    with pytest.raises(ArchiveError, match="generation 10 is not archived"):
        run.elites(10)
    with pytest.raises(ArchiveError, match="does not exist"):
        archive.open_run(tmp_path / "nothing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ArchiveError, match="holds no tt-jax run"):
        archive.open_run(tmp_path / "empty")


@ORBAX_LEFTOVER
def test_corrupt_step_is_refused_with_a_clear_error(reference, tmp_path):
    path = tmp_path / "run"
    shutil.copytree(reference, path)
    damage_step(path, 8)
    with pytest.raises(ArchiveError, match="step 8 .* unreadable"):
        archive.open_run(path).elites(5)
    assert archive.open_run(path).elites(9)[0].shape[0] == 2  # other steps still read


def test_archive_is_compact(reference):
    files = [p for p in reference.rglob("*") if p.is_file()]
    # 3 steps here; the budget is 2,000 files per 10,000 generations at 100 generations per step
    per_step = len(files) / 3
    assert per_step * 100 < 2000


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_seeds_batched_in_one_program_write_the_single_seed_archives(reference, tmp_path):
    from tt_jax.run.evolve import evolve_many

    results = evolve_many([tmp_path / "s3", tmp_path / "s5"], config=tiny_config(generations=10), seeds=[3, 5])
    assert [r.generations for r in results] == [10, 10] and results[0].evaluator_traces == 1
    assert contents(tmp_path / "s3") == contents(reference)
    evolve(tmp_path / "single5", config=tiny_config(generations=10), seed=5)
    assert contents(tmp_path / "s5") == contents(tmp_path / "single5")


def test_relative_run_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    evolve("checkpoints/seed0", config=tiny_config(generations=5), seed=0)
    assert archive.open_run("checkpoints/seed0").generations.tolist() == list(range(5))


@ORBAX_LEFTOVER
@pytest.mark.parametrize("damage", ["garbage", "truncate", "delete"])
def test_resume_falls_back_from_a_damaged_newest_step(reference, tmp_path, capsys, damage):
    path = tmp_path / "run"
    shutil.copytree(reference, path)
    damage_step(path, 10, damage)
    evolve(path, resume=True)
    err = capsys.readouterr().err
    if damage != "delete":
        assert err.count("warning:") == 1 and "resuming from generation 8" in err
        assert (path / "steps" / "10.unreadable").is_dir()  # set aside, not deleted
    assert contents(path) == contents(reference)


def test_resume_on_another_machine_is_warned_and_recorded(reference, tmp_path, capsys):
    path = tmp_path / "run"
    evolve(path, config=tiny_config(generations=5), seed=3)
    manifest = json.loads((path / "run.json").read_text())
    here = manifest["computed_on"]
    assert here == [dict(from_generation=0, **archive.computed_on())]
    evolve(path, resume=True, generations=8)  # the same machine: nothing to say or record
    assert json.loads((path / "run.json").read_text()) == manifest and "warning" not in capsys.readouterr().err
    gpu = dict(from_generation=0, platform="gpu", device_kind="NVIDIA H100 80GB HBM3", jax="0.10.2")
    (path / "run.json").write_text(json.dumps({**manifest, "computed_on": [gpu]}))  # as if begun on a GPU
    evolve(path, resume=True, generations=10)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "generations 0-7 were computed on gpu (NVIDIA H100" in err[0]
    assert json.loads((path / "run.json").read_text())["computed_on"] == [gpu, {**here[0], "from_generation": 8}]
    assert contents(path) == contents(reference)  # a warning, not a refusal: the run goes on as before


FIXTURES = Path(__file__).parent / "fixtures"


@pytest.mark.parametrize("structure", ["two_populations", "one_population", "same_genome"])
def test_archives_are_bitwise_those_made_before_the_ga_state_refactor(structure, tmp_path):
    """tests/fixtures holds archives made by the code before the GA state and the pure step were split out, one per
    population structure; today's code must write them again byte for byte (every elite, fitness, population
    and metrics line). XLA may compile differently on another platform or JAX version: then the comparison
    would be about the compiler, not the GA, and the test says so and skips."""
    fixture = FIXTURES / f"archive_{structure}"
    made = json.loads((fixture / "run.json").read_text())["computed_on"][0]
    here = archive.computed_on()
    if (made["platform"], made["jax"]) != (here["platform"], here["jax"]):
        pytest.skip(f"fixture made on {made['platform']} with JAX {made['jax']}, this is {here['platform']} "
                    f"with JAX {here['jax']}")
    evolve(tmp_path / "run", config=tiny_config(structure=structure), seed=3)

    def raw(path):
        data = contents(path)
        run = archive.open_run(path)
        for g in run.generations:  # bytes, so that even a sign of zero counts
            data[f"bytes{g}"] = [x.tobytes() for x in (*run.elites(g), *run.fitness(g))]
        return data

    assert raw(tmp_path / "run") == raw(fixture)


def test_a_probe_of_the_lock_conflicts_with_a_writer_but_not_with_another_probe(tmp_path):
    """The processes of one distributed run each probe the folder at the same moment before process 0 takes
    the lock: a probe held by one (a shared flock) must not look like a writer to the other."""
    import fcntl

    (tmp_path / ".lock").touch()
    with open(tmp_path / ".lock") as other_probe:
        fcntl.flock(other_probe, fcntl.LOCK_SH | fcntl.LOCK_NB)
        archive.probe_lock(tmp_path)  # no error: the other is only probing
    writer = archive.RunLock(tmp_path).acquire()
    try:
        with pytest.raises(ArchiveError, match="being written by another process"):
            archive.probe_lock(tmp_path)
    finally:
        writer.release()
    archive.probe_lock(tmp_path)
