import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax import ga
from tt_jax.config import GAParams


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
