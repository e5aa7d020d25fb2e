"""The registered sequential rule (tt_jax/study/sequential.py): alpha spent over the looks as the published
spending functions spend it, and, over simulated studies decided by the real decision code (the rank test, Holm,
the interval at the look's level, the words, the walk over the looks), both errors within alpha:
- "reproduced" or "contradicted" where the true shift is 0 (10,000 studies), where testing every look at the
  whole alpha exceeds it;
- "no effect" where the true shift is the band's edge (10,000 normal studies at the follow-up's looks, 5,000 of
  tied, zero-inflated values), where the registered plans' rule (the 95 % interval at every look, its edges
  inside the band) exceeds it on tied values.
The power and expected seeds under one alternative are reported."""

import json
import math

import numpy as np
import pytest

from conftest import ROOT
from tt_jax.study import decision, error_rates, power, sequential

LOOKS = [8, 16, 24]
ROW = [power.Row("shift", "f", "comparison", ("x", "y"), 1, band=0.1)]
AT_THE_LOOK = error_rates.AT_THE_LOOK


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


@pytest.mark.slow
@pytest.mark.parametrize("spending", ["obrien-fleming", "pocock"])
def test_ten_thousand_null_studies_keep_the_type_one_error_within_alpha(spending):
    null = error_rates.false_rejection(spending)
    print(f"{spending}: type I error {null['rate']:.4f} (95 % upper bound {null['upper_95']:.4f}) over 10,000 null "
          f"studies")
    assert null["studies"] == 10_000 and null["rate"] <= 0.05
    alternative = error_rates.alternative(spending)
    print(f"{spending}: under a shift of 1 sd, power {alternative['power']:.3f}, expected seeds an arm "
          f"{alternative['expected_seeds']:.1f} of {LOOKS[-1]}, stopped at looks {alternative['stopped_at']}")
    assert alternative["power"] > 0.7 and alternative["expected_seeds"] < LOOKS[-1]


@pytest.mark.slow
def test_every_look_at_the_whole_alpha_is_what_the_rule_prevents():
    """The same simulation can fail: three looks each at alpha 0.05 reject a true null more often than 0.05."""
    assert error_rates.every_look_at_alpha()["rate"] > 0.06


@pytest.mark.slow
def test_no_effect_where_the_shift_is_the_band_edge_stays_within_alpha_at_the_follow_ups_looks():
    """The noise follow-up's design: looks 16/32/48, O'Brien-Fleming, band 0.1; normal arms of sd 0.15 (about the
    spread of its seeds' regular fractions), X shifted by the band."""
    r = error_rates.false_no_effect(error_rates.edge_normal, error_rates.FOLLOW_UP_LOOKS, studies=10_000, seed=3)
    print(f"false 'no effect' {r['rate']:.4f} (95 % upper bound {r['upper_95']:.4f}; union bound "
          f"{r['union_bound']:.4f}) over 10,000 studies at a true shift of the band's edge")
    assert r["upper_95"] <= 0.05
    assert r["reproduced"] > 0.5  # the shift is there to be found: the rule is not merely silent


@pytest.mark.slow
def test_no_effect_on_tied_values_at_the_band_edge_within_alpha_where_the_registered_rule_is_not():
    r = error_rates.false_no_effect(error_rates.edge_tied, LOOKS, studies=5_000, seed=4)
    print(f"tied values: false 'no effect' {r['rate']:.4f} (95 % upper bound {r['upper_95']:.4f})")
    assert r["upper_95"] <= 0.05
    # the same draws read as the registered plans read them: the 95 % interval at every look, an interval that
    # ends on the band's edge counted inside. On a grid the interval's ends are differences of grid values, so
    # they fall on the edge, and the rule says "no effect" far more often than alpha allows.
    old = error_rates.false_no_effect(error_rates.edge_tied, LOOKS, rule=error_rates.REGISTERED, studies=2_000, seed=4)
    print(f"tied values, the registered rule: false 'no effect' {old['rate']:.4f}")
    assert old["rate"] > 0.05


def test_the_committed_error_rates_are_the_ones_the_rule_is_held_to():
    """docs quote docs/results/sequential_errors.json (python -m tt_jax.study.error_rates); the slow tests above
    recompute every entry from the same functions, and one cheap reading is recomputed here."""
    committed = json.loads((ROOT / "docs" / "results" / "sequential_errors.json").read_text())
    for entry in committed["false_rejection"].values():
        assert entry["upper_95"] <= 0.05 + 0.01 and entry["rate"] <= 0.05
    new_rule = committed["false_no_effect"]
    assert new_rule["normal_follow_up_looks"]["upper_95"] <= 0.05 and new_rule["tied"]["upper_95"] <= 0.05
    assert new_rule["tied_registered_rule"]["rate"] > 0.05
    small = error_rates.false_no_effect(error_rates.edge_tied, LOOKS, rule=error_rates.REGISTERED, studies=100, seed=4)
    assert small["rate"] > 0.05


def test_the_look_level_is_never_laxer_than_one_look_and_a_bootstrap_rule_is_not_simulated():
    alphas = sequential.look_alphas([16, 32, 48], 0.05, "obrien-fleming")
    levels = [AT_THE_LOOK.confidence(a) for a in alphas]
    assert levels == pytest.approx([1 - 2 * alphas[0], 1 - 2 * alphas[1], 0.95])  # 99.86 %, 96.86 %, 95 %
    assert AT_THE_LOOK.confidence(0.05) == pytest.approx(0.95)  # a single look: the registered 95 %
    assert decision.NoEffect().confidence(alphas[0]) == 0.95 and decision.NoEffect().edges_inside
    assert not AT_THE_LOOK.edges_inside
    result = power.simulate(ROW, error_rates.null_normal, looks=[8], alphas=[0.05], family_sizes={"f": 1}, studies=20,
                            seed=1)
    assert result["no_effect"] == {"shift": None}  # a bootstrap interval is not drawn: its rate is undefined
    with pytest.raises(ValueError, match="no_effect_level"):
        decision.NoEffect(level="each")


def test_a_pilot_draw_keeps_undefined_seeds_and_shrinks_the_shift():
    pilot = {"shift": {"x": {0: 1.0, 1: 1.2, 2: None, 3: 0.9}, "y": {4: 0.1, 5: 0.0, 6: 0.2, 7: 0.15}}}
    rng = np.random.default_rng(0)
    x, y = power.from_pilot(ROW, pilot)(rng, 4000)["shift"]
    assert np.isnan(x).mean() == pytest.approx(0.25, abs=0.03)
    half_x, _ = power.from_pilot(ROW, pilot, shrink=0.5)(np.random.default_rng(0), 4000)["shift"]
    shift = np.nanmedian(x) - np.median(y)
    assert np.nanmedian(half_x) - np.median(y) == pytest.approx(shift / 2, abs=0.05)


def test_the_power_table_decides_a_look_as_the_study_decides_it():
    """The same per-seed values, decided by the simulation's look (power.decide_look) and by the decision a study's
    rows go through (decision.summarise_shift / summarise, then decide): the same words, over draws that give
    every word."""
    rows = [power.Row("shift", "f", "comparison", ("x", "y"), 1, band=0.5),
            power.Row("other", "f", "comparison", ("x", "y"), -1, band=0.2),
            power.Row("claim", "g", "paper", ("x",), 1, null=0.0, band=0.1)]
    rng = np.random.default_rng(5)
    seen = set()
    for shift, sd in ((0.0, 0.1), (2.0, 1.0), (-2.0, 1.0), (0.3, 1.0), (0.0, 0.01)):
        values = {"shift": (rng.normal(shift, sd, 12), rng.normal(0, sd, 12)),
                  "other": (rng.normal(-shift, sd, 12), rng.normal(0, sd, 12)),
                  "claim": rng.normal(shift, sd, 12)}
        words = power.decide_look(rows, values, n=12, alpha=0.05, family_sizes={"f": 2, "g": 1}, no_effect=AT_THE_LOOK)
        study_rows = [dict(name=r.name, family=r.family, null=0.0, band=r.band,
                           **decision.summarise_shift(dict(enumerate(values[r.name][0])),
                                                      dict(enumerate(values[r.name][1])), direction=r.direction,
                                                      resamples=0, interval_method="moses", confidence=0.95))
                      for r in rows[:2]]
        study_rows.append(dict(name="claim", family="g", null=0.0, band=0.1,
                               **decision.summarise(dict(enumerate(values["claim"])), 1, null=0.0, resamples=0)))
        decided = {r["name"]: r["verdict"] for r in decision.decide(study_rows, 0.05, edges=False)}
        assert words == decided
        seen |= set(words.values())
    assert {"reproduced", "contradicted", "no effect"} <= seen, seen
