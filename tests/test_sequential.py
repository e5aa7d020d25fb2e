"""The registered sequential rule (tt_jax/study/sequential.py): alpha spent over the looks as the published
spending functions spend it, and, over 10,000 simulated studies decided by the real decision code (the rank test,
Holm, the words, the walk over the looks), a type I error at or below alpha under the null, where testing every
look at the whole alpha exceeds it; the power and expected seeds under one alternative are reported."""

import math

import numpy as np
import pytest
from scipy import stats as sps

from tt_jax.study import power, sequential

LOOKS = [8, 16, 24]
ROW = [power.Row("shift", "f", "comparison", ("x", "y"), 1, band=0.1)]


def test_spending_is_the_lan_demets_functions():
    # O'Brien-Fleming type at t = 1/2: 2 - 2 Phi(1.95996 / 0.70711) = 2 - 2 Phi(2.7718) = 0.005575 (gsDesign's sfLDOF)
    assert sequential.spent(0.5, 0.05, "obrien-fleming") == pytest.approx(0.005575, abs=2e-6)
    # Pocock type at t = 1/2: 0.05 ln(1 + (e - 1) / 2) = 0.05 * 0.620115 = 0.031006 (gsDesign's sfLDPocock)
    assert sequential.spent(0.5, 0.05, "pocock") == pytest.approx(0.031006, abs=2e-6)
    for spending in sequential.SPENDING:
        alphas = sequential.look_alphas(LOOKS, 0.05, spending)
        assert math.fsum(alphas) == pytest.approx(0.05) and all(a > 0 for a in alphas)
    assert sequential.look_alphas(LOOKS, 0.05, "bonferroni") == [0.05 / 3] * 3


def test_the_walk_stops_at_the_first_look_where_every_row_is_decided_and_keeps_earlier_words():
    words = {1: dict(a="reproduced", b="inconclusive"), 2: dict(a="inconclusive", b="no effect"),
             3: dict(a="contradicted", b="contradicted")}
    reached = sequential.walk([2, 4, 6], 6, lambda k, n: words[k])
    assert [x["look"] for x in reached] == [1, 2]
    assert reached[-1]["decided"] == dict(a=1, b=2)  # a's look-1 word stands although look 2 said otherwise
    waiting = sequential.walk([2, 4, 6], 3, lambda k, n: dict(a="inconclusive"))
    assert [x["look"] for x in waiting] == [1]  # look 2's seeds are not all there: it waits


def null_draw(rng, n):
    return {"shift": (rng.normal(0, 1, n), rng.normal(0, 1, n))}


def shifted_draw(rng, n):
    return {"shift": (rng.normal(1.0, 1, n), rng.normal(0, 1, n))}


@pytest.mark.slow
@pytest.mark.parametrize("spending", ["obrien-fleming", "pocock"])
def test_ten_thousand_null_studies_keep_the_type_one_error_within_alpha(spending):
    alphas = sequential.look_alphas(LOOKS, 0.05, spending)
    null = power.simulate(ROW, null_draw, LOOKS, alphas, {"f": 1}, 10_000, seed=1)
    rate = null["reproduced"]["shift"] + null["contradicted"]["shift"]
    upper = sps.binomtest(round(rate * 10_000), 10_000).proportion_ci(0.95).high
    print(f"{spending}: type I error {rate:.4f} (95 % upper bound {upper:.4f}) over 10,000 null studies")
    assert rate <= 0.05
    alternative = power.simulate(ROW, shifted_draw, LOOKS, alphas, {"f": 1}, 2_000, seed=2)
    print(f"{spending}: under a shift of 1 sd, power {alternative['reproduced']['shift']:.3f}, expected seeds an arm "
          f"{alternative['expected_seeds']:.1f} of {LOOKS[-1]}, stopped at looks {alternative['stopped_at']}")
    assert alternative["reproduced"]["shift"] > 0.7 and alternative["expected_seeds"] < LOOKS[-1]


@pytest.mark.slow
def test_every_look_at_the_whole_alpha_is_what_the_rule_prevents():
    """The same simulation can fail: three looks each at alpha 0.05 reject a true null more often than 0.05."""
    naive = power.simulate(ROW, null_draw, LOOKS, [0.05] * 3, {"f": 1}, 10_000, seed=1)
    assert naive["reproduced"]["shift"] + naive["contradicted"]["shift"] > 0.06


def test_a_pilot_draw_keeps_undefined_seeds_and_shrinks_the_shift():
    pilot = {"shift": {"x": {0: 1.0, 1: 1.2, 2: None, 3: 0.9}, "y": {4: 0.1, 5: 0.0, 6: 0.2, 7: 0.15}}}
    rng = np.random.default_rng(0)
    x, y = power.from_pilot(ROW, pilot)(rng, 4000)["shift"]
    assert np.isnan(x).mean() == pytest.approx(0.25, abs=0.03)
    half_x, _ = power.from_pilot(ROW, pilot, shrink=0.5)(np.random.default_rng(0), 4000)["shift"]
    shift = np.nanmedian(x) - np.median(y)
    assert np.nanmedian(half_x) - np.median(y) == pytest.approx(shift / 2, abs=0.05)
