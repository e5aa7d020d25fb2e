import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.turn_taking.config import FitnessParams
from tt_jax.turn_taking.model import fitness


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


def test_the_sum_form_of_f_predict_sees_both_agents():
    """With the paper's product one perfect predictor zeroes F_predict whatever the other does; the sum does not."""
    from tt_jax.turn_taking.config import FitnessParams
    from tt_jax.turn_taking.model.fitness import game_score, GameSummary, predict_fitness

    summary = lambda pa, pb: GameSummary(*(np.float32(x) for x in (0, 0, pa, pb, 0, 0, 100)))
    assert predict_fitness(summary(0.0, 50.0)) == 0.0
    assert predict_fitness(summary(0.0, 50.0), "sum") == -50.0
    # normalised per length: the mean error per step, summed over the two agents
    assert float(game_score(summary(10.0, 30.0), FitnessParams(s1=0.0, s2=1.0, predict_form="sum"))) == pytest.approx(
        -0.4
    )


def test_the_skill_form_of_f_predict_is_relative_to_persistence():
    """rho = Q / (P + Q): 1 for a perfect predictor, 1/2 for one as good as persistence, -> 0 for a hopeless one;
    F_predict = rho_a x rho_b, which no normalisation per length rescales."""
    from tt_jax.turn_taking.config import FitnessParams
    from tt_jax.turn_taking.model.fitness import game_score, GameSummary, predict_fitness, relative_precision

    assert float(relative_precision(np.float32(0.0), np.float32(4.0))) == pytest.approx(1.0)
    assert float(relative_precision(np.float32(4.0), np.float32(4.0))) == pytest.approx(0.5)
    assert float(relative_precision(np.float32(396.0), np.float32(4.0))) == pytest.approx(0.01)
    assert float(relative_precision(np.float32(0.0), np.float32(0.0))) == pytest.approx(0.5)  # nothing moved
    # the skill 1 - P/Q maps monotonically onto rho = 1 / (2 - skill)
    p, q = np.float32([0.5, 2.0, 8.0]), np.float32(2.0)
    np.testing.assert_allclose(relative_precision(p, q), 1 / (2 - (1 - p / q)), rtol=1e-6)

    summary = lambda pa, pb, qa, qb: GameSummary(*(np.float32(x) for x in (0, 0, pa, pb, 0, 0, 100, qa, qb)))
    assert float(predict_fitness(summary(1.0, 3.0, 1.0, 1.0), "skill")) == pytest.approx(0.5 * 0.25)
    # a perfect predictor beside a hopeless one earns little: the product needs both
    assert float(predict_fitness(summary(0.0, 99.0, 1.0, 1.0), "skill")) == pytest.approx(0.01)
    params = FitnessParams(s1=0.0, s2=2.0, predict_form="skill")
    assert float(game_score(summary(1.0, 3.0, 1.0, 1.0), params)) == pytest.approx(2.0 * 0.125)


def test_the_log_forms_of_f_predict_reward_relative_improvements():
    """"log": -(log(mean P_a + floor) + log(mean P_b + floor)) / 2, the log of eq. (10) per step; "log_skill": the
    same against persistence, 0 at persistence level. Halving an error earns log 2 / 2 wherever it starts."""
    from tt_jax.turn_taking.config import FitnessParams
    from tt_jax.turn_taking.model.fitness import game_score, GameSummary, predict_fitness

    summary = lambda pa, pb, qa, qb: GameSummary(*(np.float32(x) for x in (0, 0, pa, pb, 0, 0, 100, qa, qb)))
    half = lambda form, p: float(predict_fitness(summary(p / 2, 10.0, 5.0, 5.0), form, 1e-9)
                                 - predict_fitness(summary(p, 10.0, 5.0, 5.0), form, 1e-9))
    for form in ("log", "log_skill"):
        assert half(form, 80.0) == pytest.approx(np.log(2) / 2, rel=1e-5)
        assert half(form, 0.8) == pytest.approx(np.log(2) / 2, rel=1e-5)
    assert float(predict_fitness(summary(5.0, 5.0, 5.0, 5.0), "log_skill")) == pytest.approx(0.0, abs=1e-6)
    assert float(predict_fitness(summary(10.0, 10.0, 5.0, 5.0), "log_skill", 1e-9)) == pytest.approx(-np.log(2))
    # the floor bounds a perfect predictor's reward: -log(floor)
    assert float(predict_fitness(summary(0.0, 0.0, 5.0, 5.0), "log", 1e-4)) == pytest.approx(-np.log(1e-4), rel=1e-5)
    # scale-free in T: never divided by it
    params = FitnessParams(s1=0.0, s2=0.5, predict_form="log", predict_floor=1e-9)
    assert float(game_score(summary(10.0, 10.0, 1.0, 1.0), params)) == pytest.approx(-0.5 * np.log(0.1), rel=1e-5)


def test_bearing_wrap_moves_the_jump_of_y1_from_behind_to_the_right_side():
    from tt_jax.turn_taking.config import NetworkParams
    from tt_jax.turn_taking.model import sensors, vehicle

    me = vehicle.initial_state(0.0, 0.0, 0.0)  # facing +x: left is +y
    at = lambda x, y: vehicle.initial_state(x, y, 0.0)
    y1 = lambda other, wrap: float(sensors.sensor_inputs(me, other, NetworkParams(bearing_wrap=wrap))[0])
    behind_left, behind_right = at(-10.0, 1e-3), at(-10.0, -1e-3)
    assert abs(y1(behind_left, "behind") - y1(behind_right, "behind")) > 0.99  # the paper-style jump, behind
    assert abs(y1(behind_left, "right") - y1(behind_right, "right")) < 1e-3  # continuous behind
    assert abs(y1(at(1e-3, -10.0), "right") - y1(at(-1e-3, -10.0), "right")) > 0.99  # the jump on the right
    assert abs(y1(at(10.0, 0.0), "right") - 0.25) < 1e-6 and abs(y1(at(-10.0, 0.0), "right") - 0.75) < 1e-6


@pytest.mark.parametrize("persistence", [False, True])
def test_a_tally_kept_step_by_step_is_summarize_bit_for_bit(persistence):
    """evaluate.play_games tallies each game inside its scan: the same sums, in the same order, as summarize."""
    rng = np.random.default_rng(3)
    steps, games, min_hold = 300, 16, 5
    ga, gb = (jnp.asarray(rng.random((steps, games)) < p) for p in (0.4, 0.3))
    errors = [jnp.asarray(rng.random((steps, games)) ** 3, jnp.float32) for _ in range(4 if persistence else 2)]
    t = fitness.empty_tally((games,), persistence)
    for s in range(steps):
        t = fitness.tally(t, ga[s], gb[s], *(e[s] for e in errors[:2]), min_hold, *(e[s] for e in errors[2:]))
    tallied = fitness.tallied_summary(t, steps)
    for g in range(games):
        whole = fitness.summarize(ga[:, g], gb[:, g], *(e[:, g] for e in errors[:2]), steps, min_hold,
                                  *(e[:, g] for e in errors[2:]))
        for name, value in whole._asdict().items():
            if value is not None:
                assert np.asarray(getattr(tallied, name))[g].tobytes() == np.asarray(value).tobytes(), name
