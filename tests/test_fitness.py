import jax.numpy as jnp
import pytest

from tt_jax.config import FitnessParams
from tt_jax.model import fitness


def flags(text):
    """'aab.b' -> (turn_a, turn_b): 'a' a has the turn, 'b' b has it, '.' nobody."""
    return jnp.array([c == "a" for c in text]), jnp.array([c == "b" for c in text])


def summary_of(text, length=None, errors=(0.0, 0.0), min_hold=1):
    ga, gb = flags(text)
    n = len(text)
    return fitness.summarize(ga, gb, jnp.full(n, errors[0]), jnp.full(n, errors[1]), n if length is None else length,
                             min_hold)


def test_turn_fitness_is_product_of_turn_counts():
    s = summary_of("aaab.bb..")
    assert float(s.turn_a) == 3 and float(s.turn_b) == 3
    assert float(fitness.turn_fitness(s)) == 9
    assert float(fitness.turn_performance(s)) == pytest.approx(9 / (9 / 2) ** 2)


def test_sums_stop_at_the_game_length():
    s = summary_of("aabbbbbb", length=4, errors=(0.5, 0.25))
    assert float(s.turn_a) == 2 and float(s.turn_b) == 2
    assert float(s.prediction_error_a) == pytest.approx(2.0) and float(s.prediction_error_b) == pytest.approx(1.0)
    assert float(fitness.predict_fitness(s)) == pytest.approx(-2.0)
    assert float(fitness.turn_performance(s)) == pytest.approx(1.0)


def test_game_score_weights_and_normalisation():
    s = summary_of("aabb", errors=(0.5, 0.25))
    raw = fitness.game_score(s, FitnessParams(s1=2.0, s2=3.0, normalize_per_length=False))
    assert float(raw) == pytest.approx(2 * 4 - 3 * 2.0)
    normalised = fitness.game_score(s, FitnessParams(s1=2.0, s2=3.0))
    assert float(normalised) == pytest.approx(2 * 4 / 4 - 3 * 2.0 / 16)


@pytest.mark.parametrize(
    "text, min_hold, switches",
    [
        ("aaaaabbbbbaaaaa", 5, 2),
        ("aaaaabbbbbaaaaa", 6, 0),  # no turn held long enough
        ("abababababab", 1, 11),
        ("abababababab", 2, 0),  # flicker is not turn-taking
        ("aaaaa...aaaaa", 5, 0),  # a gap with nobody's turn is no switch
        ("aaa..bbb..aaa", 3, 2),
        ("aaaaabbab", 5, 0),  # b never held the turn for 5 steps
        ("....", 1, 0),
    ],
)
def test_role_switches(text, min_hold, switches):
    ga, gb = flags(text)
    counted, _ = fitness.role_switches(ga, gb, min_hold)
    assert int(counted) == switches


def test_mean_hold_and_share():
    s = summary_of("aaaa..bb..aaaa")
    assert float(s.turn_runs) == 3
    assert float(fitness.mean_hold(s)) == pytest.approx(10 / 3)
    assert float(fitness.turn_share_a(s)) == pytest.approx(0.8)
    assert float(fitness.turn_share_a(summary_of("...."))) == 0.5
