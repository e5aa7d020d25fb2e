"""`ga.tell`'s selection on hand-made fitness: which genomes become elites, in which order, and what the next
population is made of, for every population structure (paper section 4.1). The genomes are labelled by their
values, so a wrong row is seen at once; A's and B's fitness orders differ, so ranking one population by the
other's fitness fails, and the two runs of the batch differ, so mixing runs up fails too."""

import numpy as np
import pytest

from tt_jax import ga
from tt_jax.protocol import Evaluation
from tt_jax.turn_taking.batch.evaluate import pair_scores
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model.fitness import GameSummary

P, E, D, LENGTH = 6, 2, 40, 128.0  # T = 128: every score below is a binary fraction, exact in float32
SIGMA, RATE = 0.3, 0.1

# fitness [S, P] as evaluated: run 0 and run 1, A's and B's orders all different; run 1 has a tie (agents 1, 4)
FITNESS_A = np.float32([[0.5, 0.1, 0.0, 0.9, 0.3, 0.2],
                        [0.2, 0.7, 0.1, 0.0, 0.7, 0.4]])
FITNESS_B = np.float32([[0.1, 0.8, 0.4, 0.0, 0.6, 0.7],
                        [0.9, 0.0, 0.3, 0.5, 0.1, 0.2]])
# same_genome: pair (i, i)'s turn_b (turn_a is LENGTH / 2), so its score is turn_b / 64: run 0 ranks 2, 5, 0, ...
DIAGONAL_TURN_B = np.float32([[30, 5, 45, 0, 10, 40],
                              [1, 2, 3, 4, 50, 6]])


def best_first(f):
    """Indices by decreasing f, ties in population order: the order the GA must rank by, written plainly."""
    return sorted(range(len(f)), key=lambda i: (-float(f[i]), i))


def config(structure):
    return Config().replace(ga={"population": P, "elites": E, "structure": structure, "mutation_rate": RATE,
                                "mutation_sigma": SIGMA})


def populations(structure):
    """[S, P, D]: gene k of agent i of run s of A is 1000 s + 10 i + k / 100, of B the same + 500 (B is A for
    one_population): every genome tells which it is, far apart beside the mutations (sigma 0.3)."""
    s, i, k = np.meshgrid(np.arange(2), np.arange(P), np.arange(D), indexing="ij")
    a = (1000 * s + 10 * i + k / 100).astype(np.float32)
    return a, (a if structure == "one_population" else a + 500)


def evaluation(c):
    """Games [S, P_a, P_b, lengths] whose switches name the pairing (10 i + j, for the metrics), with turn_b
    giving the same_genome scores on the diagonal, and the fitness above (as `evaluate.score` would return them
    for two populations; the structures other than two_populations re-derive theirs in `selection_fitness`)."""
    S, L = 2, len(c.game.episode_lengths)
    shape = (S, P, P, L)
    turn_b = np.full(shape, 7.0, np.float32)
    for s in range(S):
        for i in range(P):
            turn_b[s, i, i] = DIAGONAL_TURN_B[s, i]
    i, j = np.meshgrid(np.arange(P), np.arange(P), indexing="ij")
    zeros = np.zeros(shape, np.float32)
    games = GameSummary(turn_a=np.full(shape, LENGTH / 2, np.float32), turn_b=turn_b,
                        prediction_error_a=zeros, prediction_error_b=zeros,
                        switches=np.broadcast_to((10 * i + j)[None, :, :, None], shape).astype(np.float32),
                        turn_runs=np.ones(shape, np.float32), length=np.full(shape, LENGTH, np.float32))
    return Evaluation(FITNESS_A, FITNESS_B, games)


def expected_fitness(structure):
    """The fitness each population must be ranked by, computed here by hand: [S, P] for A and for B."""
    if structure == "one_population":
        mean = (FITNESS_A + FITNESS_B) / 2
        return mean, mean
    if structure == "same_genome":
        own = DIAGONAL_TURN_B / np.float32(LENGTH / 2)  # s1 F_turn / (T/2)^2 = turn_b / 64; F_predict = 0
        return own, own
    return FITNESS_A, FITNESS_B


def tell(structure):
    c = config(structure)
    pops_a, pops_b = populations(structure)
    state = ga.init([11, 12], c, pops=(pops_a, pops_b))
    keys = ga.generation_keys(state)
    new, record = ga.tell(state, keys, evaluation(c), c)
    return c, state, keys, new, record


STRUCTURES = ["two_populations", "one_population", "same_genome"]


def test_the_hand_made_orders_differ():
    """The cases are worth having: A's and B's rankings, the mean's and the diagonal's all differ in each run,
    and the plain rule `best_first` puts the tie of run 1 in population order."""
    for s in range(2):
        orders = [best_first(f[s]) for f in (FITNESS_A, FITNESS_B, (FITNESS_A + FITNESS_B) / 2,
                                             expected_fitness("same_genome")[0])]
        assert all(o[:E] != p[:E] for k, o in enumerate(orders) for p in orders[k + 1:]), (s, orders)
    assert best_first(FITNESS_A[1])[:2] == [1, 4]
    np.testing.assert_array_equal(np.diagonal(pair_scores(evaluation(config("same_genome")).games,
                                                          config("same_genome")), axis1=-2, axis2=-1),
                                  expected_fitness("same_genome")[0])


@pytest.mark.parametrize("structure", STRUCTURES)
def test_selection_fitness_is_the_structures(structure):
    c = config(structure)
    fit_a, fit_b = ga.selection_fitness(evaluation(c), c)
    want_a, want_b = expected_fitness(structure)
    np.testing.assert_array_equal(fit_a, want_a)
    np.testing.assert_array_equal(fit_b, want_b)


@pytest.mark.parametrize("structure", STRUCTURES)
def test_the_elites_are_the_best_by_each_populations_own_fitness_best_first(structure):
    c, state, keys, new, record = tell(structure)
    want_a, want_b = expected_fitness(structure)
    assert record.generation == 0 and new.generation == 1
    for s in range(2):
        order_a, order_b = best_first(want_a[s]), best_first(want_b[s])
        np.testing.assert_array_equal(record.elites_a[s], state.pops_a[s][order_a[:E]], err_msg=f"run {s} A")
        np.testing.assert_array_equal(record.elites_b[s], state.pops_b[s][order_b[:E]], err_msg=f"run {s} B")
        # the record's fitness: all P values, sorted best first, the elites' first
        np.testing.assert_array_equal(record.fitness_a[s], want_a[s][order_a])
        np.testing.assert_array_equal(record.fitness_b[s], want_b[s][order_b])
        assert np.all(np.diff(record.fitness_a[s]) <= 0) and np.all(np.diff(record.fitness_b[s]) <= 0)
        # the metrics of the run: the best agents' fitness and the games of the best A against the best B
        m = record.metrics[s]
        assert m["best_fitness_a"] == want_a[s][order_a[0]] and m["best_fitness_b"] == want_b[s][order_b[0]]
        assert m["mean_fitness_a"] == pytest.approx(float(np.mean(want_a[s])))
        assert m["pair_switches"] == 10 * order_a[0] + order_b[0]
        assert m["mutation_sigma"] == pytest.approx(SIGMA)
    if structure == "one_population":  # one population: B is A, bred once
        assert new.pops_b is new.pops_a or np.array_equal(new.pops_b, new.pops_a)
        np.testing.assert_array_equal(record.elites_b, record.elites_a)


@pytest.mark.parametrize("structure", STRUCTURES)
def test_the_next_population_is_the_elites_then_mutated_copies_of_them(structure):
    c, state, keys, new, record = tell(structure)
    sigma = float(ga.mutation_schedule(c.ga)(state.generation))
    changed = 0
    for s in range(2):
        for pops, elites, key in (
            (new.pops_a, record.elites_a, keys[s, 1]),
            (new.pops_b, record.elites_b, keys[s, 1 if structure == "one_population" else 2]),
        ):
            pop = np.asarray(pops[s])
            assert pop.shape == (P, D)
            np.testing.assert_array_equal(pop[:E], elites[s])  # the elites survive unchanged, best first
            for i in range(E, P):  # offspring i copies elite (i - E) mod E, each gene kept or moved by N(0, sigma^2)
                parent = elites[s][(i - E) % E]
                moved = pop[i] != parent
                assert np.all(np.abs(pop[i] - parent) < 6 * sigma), (s, i)
                changed += moved.sum()
            # reproduce's contract, with this population's own key of generation_keys (tell breeds under jit:
            # bitwise the same on CPU, but a compiler may fuse the mutation's multiply-add)
            np.testing.assert_allclose(pop, np.asarray(ga.reproduce(key, elites[s], P, RATE, sigma)), rtol=0, atol=1e-6)
    offspring_genes = 2 * 2 * (P - E) * D
    assert 0.02 < changed / offspring_genes < 0.25  # about RATE of the offspring's genes move
    if structure == "same_genome":  # a child's halves share their parent: B's elites are A's genomes + 500
        np.testing.assert_array_equal(record.elites_b, record.elites_a + 500)


def test_a_second_generation_ranks_the_new_population():
    """tell's state goes on: the next call ranks the population it bred, and counts the generation."""
    c, state, keys, new, record = tell("two_populations")
    again, second = ga.tell(new, ga.generation_keys(new), evaluation(c), c)
    assert second.generation == 1 and again.generation == 2
    for s in range(2):
        np.testing.assert_array_equal(second.elites_a[s], new.pops_a[s][best_first(FITNESS_A[s])[:E]])
        np.testing.assert_array_equal(second.elites_b[s], new.pops_b[s][best_first(FITNESS_B[s])[:E]])
