"""The task layer (tt_jax.tasks): a config names its task, the GA and the run loop evolve any task, and the
perceptual crossing task evolves, archives, resumes and exports like the turn-taking model, in float64, with
an archived fitness that a replay of its pair reproduces. (Turn-taking through the task layer, bitwise as
before: tests/test_archive.py's fixture archives.)"""

import json

import jax
import numpy as np
import pytest

from tt_jax import ga, tasks
from tt_jax.cli.evolve import main as evolve_main
from tt_jax.config import ConfigError
from tt_jax.pce.batch.evaluate import evaluate_pairs
from tt_jax.pce.config import PCEConfig
from tt_jax.run import archive
from tt_jax.run.evaluator import Evaluator
from tt_jax.run.evolve import evolve
from tt_jax.turn_taking.config import Config

from conftest import assert_refused

TINY = {"task": "perceptual_crossing",
        "pce": {"agent": {"num_neurons": 1}, "trials": {"num_steps": 60, "num_trials": 3},
                "performance": {"function": "DISTANCE"}},
        "ga": {"population": 6, "elites": 2, "generations": 4, "checkpoint_every": 2}}


def tiny_pce(**ga_fields) -> PCEConfig:
    return tasks.config_from_dict({**TINY, "ga": {**TINY["ga"], **ga_fields}})


@pytest.fixture(scope="module")
def pce_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("pce") / "run"
    evolve(path, config=tiny_pce(), seed=1)
    return path


def test_a_config_names_its_task_and_a_config_without_one_is_turn_taking():
    assert type(tasks.config_from_dict({})) is Config
    assert tasks.config_from_dict({"task": "turn_taking"}) == Config()
    pce = tasks.config_from_dict({"task": "perceptual_crossing"})
    assert type(pce) is PCEConfig and tasks.of(pce) is tasks.PERCEPTUAL_CROSSING
    assert tasks.of(Config()) is tasks.TURN_TAKING
    assert tasks.config_from_dict(json.loads(pce.to_json())) == pce
    # the PCE GA's defaults are its own (population 48, aligned pairs), also where the file names a GA field
    assert tasks.config_from_dict({"task": "perceptual_crossing", "ga": {"generations": 5}}).ga.population == 48
    known = "(line_meeting, )?perceptual_crossing, turn_taking"  # the toy test's task where it has registered
    with pytest.raises(ConfigError, match=f"unknown task 'chase'; known: {known}"):
        tasks.config_from_dict({"task": "chase"})
    with pytest.raises(ConfigError, match="one_population"):
        tiny_pce(structure="one_population")
    with pytest.raises(ConfigError, match="unknown key config.vehicle"):
        tasks.config_from_dict({"task": "perceptual_crossing", "vehicle": {}})


def test_a_pce_run_is_float64_within_its_gene_range_and_its_fitness_is_its_pairs_replay(pce_run):
    run = archive.open_run(pce_run)
    config = run.config
    assert isinstance(config, PCEConfig) and list(run.generations) == [0, 1, 2, 3]
    for g in run.generations:
        elites_a, elites_b = run.elites(g)
        fit_a, fit_b = run.fitness(g)
        assert elites_a.dtype == np.float64 and fit_a.dtype == np.float64
        assert np.all(np.abs(elites_a) <= 1) and np.all(np.abs(elites_b) <= 1)  # pyevolver's clip to [-1, 1]
        np.testing.assert_array_equal(fit_a, fit_b)  # same_genome: a pair's halves share its fitness
        assert np.all(np.diff(fit_a) <= 0)  # best first
        # the archived fitness of the elite pairs (A_i, B_i) is their performance replayed by evaluate_pairs
        replayed = evaluate_pairs(config.pce, elites_a, elites_b).performance
        np.testing.assert_allclose(replayed, fit_a[: len(elites_a)], rtol=0, atol=1e-12)
    # generations 1-3 keep generation g-1's elites: the best fitness never falls
    best = [run.fitness(g)[0][0] for g in run.generations]
    assert best == sorted(best)


def archived(path) -> dict:
    """What a run archives, to the byte: its config, every elite and fitness, the last population, the metrics."""
    run = archive.open_run(path)
    data = {"config": run.config.to_dict(), "metrics": (path / "metrics.jsonl").read_bytes()}
    for g in run.generations:
        data[g] = [x.tobytes() for x in (*run.elites(g), *run.fitness(g))]
    data["population"] = [x.tobytes() for x in run.population()]
    return data


def test_a_resumed_pce_run_is_the_uninterrupted_one(pce_run, tmp_path):
    evolve(tmp_path / "run", config=tiny_pce(generations=3), seed=1)  # stops mid-chunk: steps 2, 3
    evolve(tmp_path / "run", resume=True, generations=4)
    assert archived(tmp_path / "run") == archived(pce_run)
    evolve(tmp_path / "other", config=tiny_pce(), seed=2)
    assert archived(tmp_path / "other")[3] != archived(pce_run)[3]


def test_two_populations_score_every_pairing_and_rank_by_the_mean_over_partners():
    config = tiny_pce(structure="two_populations", population=3, elites=1)
    task = tasks.of(config)
    state = ga.init([0], config, task=task)
    with jax.enable_x64(True):
        ev = Evaluator(config, task=task)(state.pops_a, state.pops_b, ga.generation_keys(state)[:, 0])
        perf = ev.games.performance[0]  # [P_a, P_b]
        a = np.repeat(state.pops_a[0], 3, axis=0)
        b = np.tile(state.pops_b[0], (3, 1))
    np.testing.assert_allclose(perf.ravel(), evaluate_pairs(config.pce, a, b).performance, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ev.fitness_a[0], perf.mean(axis=1))
    np.testing.assert_allclose(ev.fitness_b[0], perf.mean(axis=0))


def test_the_turn_taking_model_stays_float32_beside_a_pce_run(pce_run):
    genomes = tasks.TURN_TAKING.random_genomes(jax.random.PRNGKey(0), 2, Config())
    assert genomes.dtype == np.float32 and not jax.config.jax_enable_x64


def test_the_command_line_evolves_a_pce_config_and_refuses_vehicle_options(tmp_path, capsys):
    path = tmp_path / "pce.json"
    path.write_text(json.dumps(TINY))
    assert_refused(evolve_main, ["--config", str(path), "--out", str(tmp_path / "run"), "--integrator", "exact"],
                   "--integrator is a setting of the turn-taking vehicles", capsys, tmp_path)
    assert evolve_main(["--config", str(path), "--out", str(tmp_path / "run"), "--generations", "2",
                        "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "2 generations" in out and "tt-jax export" in out and "tt-jax report" in out
    assert "figures.py" not in out  # the turn-taking figures are not this task's
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"task": "perceptual_crossing", "pce": {"agent": {"step_size": 0}}}))
    assert_refused(evolve_main, ["--config", str(bad), "--out", str(tmp_path / "other")],
                   "pce.agent.step_size must be > 0", capsys, tmp_path)


def test_the_cs2_config_is_the_published_cs2_run():
    from pathlib import Path

    from tt_jax.pce.analysis import pubdata

    config = tasks.load_config(Path(__file__).parents[1] / "config" / "models" / "pce_cs2.json")
    cs2 = [r for r in pubdata.load_runs() if "/CS2/" in r.name][0]
    assert config.pce == cs2.params and config.ga.population == len(cs2.genotypes_a) == 48
    assert config.ga.structure == "same_genome"  # the toolkit's two aligned populations, not shuffled
