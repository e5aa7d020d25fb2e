import jax
import numpy as np
import pytest

from tt_jax.run.evaluator import Evaluator
from tt_jax.turn_taking.model import fitness, game, network

from conftest import tiny_config

summarize = jax.jit(fitness.summarize, static_argnums=(4, 5))  # one compilation per game length


@pytest.mark.parametrize("form", ["product", "skill", "log_skill"])
@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_evaluation_matches_single_games_and_the_fitness_formula(form):
    config = tiny_config().replace(game={"sensor_noise": 0.0, "episode_lengths": [20, 30]},
                                   fitness={"predict_form": form, "s2": 0.5})
    pop_a = network.random_genomes(jax.random.PRNGKey(0), 4, config.network)
    pop_b = network.random_genomes(jax.random.PRNGKey(1), 4, config.network)
    ev = Evaluator(config)(pop_a, pop_b, jax.random.PRNGKey(2))
    assert ev.fitness_a.shape == (4,) and ev.games.turn_a.shape == (4, 4, 2)
    scores = np.zeros((4, 4))
    for i in range(4):
        for j in range(4):
            for k, T in enumerate((20, 30)):
                trace = game.play(pop_a[i], pop_b[j], jax.random.PRNGKey(9), config, T, record=False)
                s = summarize(trace.turn_a, trace.turn_b, trace.prediction_error_a, trace.prediction_error_b, T,
                              config.game.min_turn_hold, trace.persistence_error_a, trace.persistence_error_b)
                assert float(ev.games.turn_a[i, j, k]) == float(s.turn_a)
                assert float(ev.games.prediction_error_b[i, j, k]) == pytest.approx(
                    float(s.prediction_error_b), rel=1e-5
                )
                if form != "product":
                    assert float(ev.games.persistence_error_a[i, j, k]) == pytest.approx(
                        float(s.persistence_error_a), rel=1e-5)
                scores[i, j] += float(fitness.game_score(s, config.fitness)) / 2
    np.testing.assert_allclose(np.array(ev.fitness_a), scores.mean(axis=1), rtol=1e-5)
    np.testing.assert_allclose(np.array(ev.fitness_b), scores.mean(axis=0), rtol=1e-5)


def test_compiled_once_across_generations():
    config = tiny_config()
    evaluator = Evaluator(config)
    for g in range(4):
        pops = network.random_genomes(jax.random.PRNGKey(g), 8, config.network)
        jax.block_until_ready(evaluator(pops[:4], pops[4:], jax.random.PRNGKey(100 + g)))
    assert evaluator.traces == 1


def test_noise_gives_each_game_its_own_draw():
    config = tiny_config()
    pop = network.random_genomes(jax.random.PRNGKey(0), 4, config.network)
    evaluator = Evaluator(config)
    one = evaluator(pop, pop, jax.random.PRNGKey(0))
    again = evaluator(pop, pop, jax.random.PRNGKey(0))
    other = evaluator(pop, pop, jax.random.PRNGKey(1))
    np.testing.assert_array_equal(np.array(one.fitness_a), np.array(again.fitness_a))
    assert not np.array_equal(np.array(one.fitness_a), np.array(other.fitness_a))


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_staged_games_equal_whole_games_with_the_same_noise():
    """Games of several lengths (unsorted, one repeated) run in stages give what each game run alone gives."""
    from tt_jax.turn_taking.batch.evaluate import play_games

    config = tiny_config().replace(game={"episode_lengths": [30, 10, 20, 20]}, ga={"population": 3, "elites": 1})
    pop_a = network.random_genomes(jax.random.PRNGKey(0), 3, config.network)
    pop_b = network.random_genomes(jax.random.PRNGKey(1), 3, config.network)
    key = jax.random.PRNGKey(5)
    keys = jax.random.split(key, 4 * 3)  # game (length i, pair p) draws from keys[i * 3 + p]
    staged = jax.jit(play_games, static_argnums=3)(pop_a, pop_b, keys.reshape(4, 3, -1), config)
    alone_game = jax.jit(
        lambda a, b, k, T: game.rollout(a, b, game.sensor_noise(k, T, config.game.sensor_noise), config),
        static_argnums=3,
    )
    for i, T in enumerate(config.game.episode_lengths):
        for p in range(3):
            trace = alone_game(pop_a[p], pop_b[p], keys[i * 3 + p], T)
            alone = summarize(trace.turn_a, trace.turn_b, trace.prediction_error_a, trace.prediction_error_b,
                                      T, config.game.min_turn_hold)
            for name in alone._fields:
                if getattr(alone, name) is None:  # the persistence sums, kept only for the "skill" form
                    assert getattr(staged, name) is None
                    continue
                assert float(getattr(staged, name)[i, p]) == pytest.approx(float(getattr(alone, name)), rel=1e-5), name
