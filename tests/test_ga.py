import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax import ga
from tt_jax.config import ConfigError, GAParams
from tt_jax.run import archive
from tt_jax.run.evolve import evolve
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.task import fitness_at, s2_schedule  # the turn-taking task's schedule

from conftest import tiny_config


def test_rank_is_best_first_and_stable():
    assert ga.rank(jnp.array([0.1, 0.5, 0.5, -1.0])).tolist() == [1, 2, 0, 3]


def test_elites_survive_unchanged_and_offspring_are_mutated_copies():
    elites = jax.random.normal(jax.random.PRNGKey(0), (4, 158))
    pop = ga.reproduce(jax.random.PRNGKey(1), elites, 15, rate=0.1, sigma=0.3)
    assert pop.shape == (15, 158)
    np.testing.assert_array_equal(np.array(pop[:4]), np.array(elites))
    for i in range(11):
        parent = np.array(elites[i % 4])
        changed = np.array(pop[4 + i]) != parent
        assert 0 < changed.sum() < 158 * 0.3  # about 10 % of genes move
    unmutated = ga.reproduce(jax.random.PRNGKey(1), elites, 15, rate=0.0, sigma=0.3)
    np.testing.assert_array_equal(np.array(unmutated[4:8]), np.array(elites))


def test_mutation_schedules():
    constant = ga.mutation_schedule(GAParams(mutation_sigma=0.2))
    assert float(constant(0)) == pytest.approx(0.2) and float(constant(10_000)) == pytest.approx(0.2)
    linear = ga.mutation_schedule(GAParams(mutation_sigma=0.4, mutation_schedule="linear", mutation_sigma_end=0.1,
                                           mutation_schedule_steps=100))
    assert float(linear(50)) == pytest.approx(0.25) and float(linear(500)) == pytest.approx(0.1)


def test_one_population_plays_itself(tmp_path):
    evolve(tmp_path / "run", config=tiny_config(structure="one_population"), seed=0)
    run = archive.open_run(tmp_path / "run")
    for g in run.generations:
        a, b = run.elites(g)
        np.testing.assert_array_equal(a, b)
        fa, fb = run.fitness(g)
        np.testing.assert_array_equal(fa, fb)
    pop_a, pop_b = run.population()
    np.testing.assert_array_equal(pop_a, pop_b)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_same_genome_selects_both_halves_together(tmp_path):
    config = tiny_config(structure="same_genome", population=6, elites=2)
    evolve(tmp_path / "run", config=config, seed=0)
    run = archive.open_run(tmp_path / "run")
    last = run.generations[-1]
    fa, fb = run.fitness(last)
    np.testing.assert_array_equal(fa, fb)  # a genome's fitness is its own pair's score
    elites_a, elites_b = run.elites(last)
    pop_a, pop_b = run.population()
    for i in range(2, 6):  # every child's two halves come from the same parent genome
        parent_a = np.argmin(np.abs(pop_a[i] - elites_a).sum(1))
        parent_b = np.argmin(np.abs(pop_b[i] - elites_b).sum(1))
        assert parent_a == parent_b == (i - 2) % 2


def test_unknown_structure_is_refused():
    with pytest.raises(ConfigError, match="ga.structure"):
        Config().replace(ga={"structure": "three"})


def test_a_scheduled_s2_rescoring_the_same_games_with_each_generations_weight():
    """s2 held until s2_schedule_begin, then moved linearly to s2_end; a generation is ranked by its own s2."""
    import jax

    from tt_jax.run.evaluator import Evaluator
    from tt_jax.turn_taking.model import network
    from conftest import tiny_config

    config = tiny_config().replace(fitness={"s2": 0.1, "s2_schedule": "linear", "s2_end": 1.1,
                                            "s2_schedule_begin": 10, "s2_schedule_steps": 100})
    s2 = lambda g: float(s2_schedule(config.fitness)(g))
    assert s2(0) == pytest.approx(0.1) and s2(10) == pytest.approx(0.1)
    assert s2(60) == pytest.approx(0.6) and s2(110) == pytest.approx(1.1) and s2(500) == pytest.approx(1.1)
    assert fitness_at(60, config).fitness.s2 == pytest.approx(0.6)
    constant = tiny_config()
    assert fitness_at(60, constant) is constant

    pops = network.random_genomes(jax.random.PRNGKey(0), 8, config.network)
    state = ga.GAState(60, pops[None, :4], pops[None, 4:], np.asarray(jax.random.PRNGKey(1))[None])
    keys = ga.generation_keys(state)
    ev = Evaluator(config)(state.pops_a, state.pops_b, keys[:, 0])
    _, record = ga.tell(state, keys, ev, config)
    at_60 = fitness_at(60, config)
    _, expected = ga.tell(state, keys, Evaluator(at_60)(state.pops_a, state.pops_b, keys[:, 0]), at_60)
    np.testing.assert_allclose(record.fitness_a, expected.fitness_a, rtol=1e-6)
    np.testing.assert_array_equal(record.elites_a, expected.elites_a)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_a_staged_fitness_switches_the_predict_form_at_its_generation():
    """The paper's product before fitness.stage_begin, the skill form from it on: each generation ranked by the
    form in force then, exactly as a run of that constant form would rank the same games."""
    import jax

    from tt_jax.run.evaluator import Evaluator
    from tt_jax.turn_taking.model import fitness, network
    from conftest import tiny_config

    config = tiny_config().replace(fitness={"s2": 0.5, "stage_form": "skill", "stage_begin": 30})
    assert fitness_at(29, config).fitness.predict_form == "product"
    assert fitness_at(30, config).fitness.predict_form == "skill"
    assert fitness_at(30, config).fitness.stage_form == "none"
    assert fitness.reads_persistence(config.fitness) and not fitness.reads_persistence(tiny_config().fitness)
    with pytest.raises(ConfigError, match="fitness.stage_form"):
        tiny_config().replace(fitness={"stage_form": "skil"})

    pops = network.random_genomes(jax.random.PRNGKey(0), 8, config.network)
    for generation, form in ((29, "product"), (30, "skill")):
        state = ga.GAState(generation, pops[None, :4], pops[None, 4:], np.asarray(jax.random.PRNGKey(1))[None])
        keys = ga.generation_keys(state)
        _, record = ga.tell(state, keys, Evaluator(config)(state.pops_a, state.pops_b, keys[:, 0]), config)
        constant = tiny_config().replace(fitness={"s2": 0.5, "predict_form": form})
        _, expected = ga.tell(state, keys, Evaluator(constant)(state.pops_a, state.pops_b, keys[:, 0]), constant)
        np.testing.assert_array_equal(record.fitness_a, expected.fitness_a)
        np.testing.assert_array_equal(record.elites_a, expected.elites_a)
    product = tiny_config().replace(fitness={"s2": 0.5})
    state = ga.GAState(30, pops[None, :4], pops[None, 4:], np.asarray(jax.random.PRNGKey(1))[None])
    keys = ga.generation_keys(state)
    _, other = ga.tell(state, keys, Evaluator(product)(state.pops_a, state.pops_b, keys[:, 0]), product)
    assert not np.array_equal(record.fitness_a, other.fitness_a)  # the stage changed what generation 30 ranks by
