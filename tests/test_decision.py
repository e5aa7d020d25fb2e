"""The confirmatory decision rule (tt_jax.study.decision) and the matched-window comparison
(tt_jax.turn_taking.study.windows) on constructed per-seed effects."""

import math

import numpy as np
import pytest

from tt_jax.study import decision
from tt_jax.turn_taking.study import windows


def row(name, effects, family="f", direction=1, null=0.0, band=0.05, kind="effect"):
    return dict(name=name, family=family, null=null, band=band,
                **decision.summarise(effects, direction, null=null, kind=kind, resamples=2000))


def test_ties_and_undefined_are_dropped_from_n():
    t = decision.sign_test({0: 0.0, 1: 0.2, 2: 0.3, 3: -0.1, 4: None, 5: float("nan")})
    assert (t["k"], t["against"], t["ties"], t["n"], t["defined"]) == (2, 1, 1, 3, 4)
    assert t["undefined"] == [4, 5]
    assert t["p"] == pytest.approx(1.0)  # 2 of 3: P(X >= 2) = 4 / 8, doubled


def test_direction_minus_one_counts_effects_below_the_null():
    t = decision.sign_test({0: -0.3, 1: -0.2, 2: 0.1}, direction=-1)
    assert (t["k"], t["against"]) == (2, 1)


def test_holm_against_a_hand_computation():
    # sorted: a 0.01 (x3 = 0.03), c 0.03 (x2 = 0.06), b 0.04 (x1 = 0.04, but not below the step before: 0.06)
    adjusted = decision.holm({"a": 0.01, "b": 0.04, "c": 0.03})
    assert adjusted["a"] == pytest.approx(0.03)
    assert adjusted["c"] == pytest.approx(0.06)
    assert adjusted["b"] == pytest.approx(0.06)
    assert decision.holm({"x": 0.6, "y": 0.7}) == {"x": 1.0, "y": 1.0}


def test_an_untestable_row_counts_in_its_familys_m():
    # d has no p (no seed defined): it still counts, as if p = 1, so m = 4: a x4, c x3, b x2
    adjusted = decision.holm({"a": 0.01, "b": 0.04, "c": 0.03, "d": float("nan")})
    assert adjusted["a"] == pytest.approx(0.04)
    assert adjusted["c"] == pytest.approx(0.09)
    assert adjusted["b"] == pytest.approx(0.09)
    assert math.isnan(adjusted["d"])
    with pytest.raises(ValueError):
        decision.holm({"a": 0.01, "b": 0.02}, m=1)


def test_a_family_with_an_untestable_row_is_corrected_with_its_registered_size():
    # section 4.2 of the plan: 4 rows, one of which no seed defines; m is 4, not the 3 rows that have a p
    seven = {s: 0.2 if s < 7 else None for s in range(24)}  # 7 of 7 seeds: p = 0.0156, the family's least
    mixed = {s: (-1) ** s * 0.1 for s in range(20)}
    rows = decision.decide([row("late", mixed), row("gap", seven), row("worse", mixed),
                            row("switches", {s: None for s in range(24)})])
    by = {r["name"]: r for r in rows}
    assert all(r["m"] == 4 and r["n_min"] == 8 for r in rows)
    assert math.isnan(by["switches"]["p"]) and by["switches"]["verdict"] == "inconclusive (too few seeds)"
    assert by["gap"]["p_corrected"] == pytest.approx(4 * by["gap"]["p"])  # 0.0625
    assert by["gap"]["verdict"] == "inconclusive (too few seeds)"
    # the reading that leaves the untestable row out (m = 3: 0.047, n_min 7) would have said "reproduced"
    three = decision.decide([row("late", mixed), row("gap", seven), row("worse", mixed)])
    assert {r["name"]: r["verdict"] for r in three}["gap"] == "reproduced"


def test_n_min_is_the_fewest_seeds_a_unanimous_family_member_needs():
    for m, n in ((1, 6), (2, 7), (3, 7), (4, 8), (6, 8)):
        assert decision.n_min(m) == n
        assert 2 * 0.5 ** n < 0.05 / m <= 2 * 0.5 ** (n - 1)


def test_all_zero_effects_are_never_reproduced():
    rows = decision.decide([row("zero", {s: 0.0 for s in range(24)})])
    assert rows[0]["n"] == 0 and rows[0]["ties"] == 24
    assert rows[0]["verdict"] == "no effect"
    few = decision.decide([row("zero", {s: 0.0 for s in range(3)})])
    assert few[0]["verdict"] == "inconclusive (too few seeds)"


def test_the_words_separate_direction_opposite_no_signal_and_too_few_seeds():
    rng = np.random.default_rng(1)
    rows = decision.decide([
        row("with", {s: 0.2 + 0.01 * s for s in range(24)}),
        row("against", {s: -0.2 - 0.01 * s for s in range(24)}),
        row("small", {s: 0.01 * (-1) ** s for s in range(24)}),
        row("wide", {s: float(rng.normal(0, 0.5)) for s in range(24)}),
        row("few", {s: 0.3 if s < 5 else None for s in range(24)}),
    ])
    words = {r["name"]: r["verdict"] for r in rows}
    assert words == {"with": "reproduced", "against": "contradicted", "small": "no effect", "wide": "inconclusive",
                     "few": "inconclusive (too few seeds)"}
    assert all(r["m"] == 5 and r["n_min"] == 8 for r in rows)


def test_holm_decides_within_the_family_only():
    # 7 of 8 in the direction: p = 0.0703 two-sided, not significant even alone; 8 of 8: p = 0.0078, below
    # 0.05 / 2 in a family of two but not in a family of seven
    eight = {s: 0.5 for s in range(8)}
    alone = decision.decide(
        [row("a", eight, family="x"), row("b", {s: -0.1 if s else 0.1 for s in range(8)}, family="x")]
    )
    assert alone[0]["verdict"] == "reproduced"
    crowded = decision.decide(
        [row("a", eight, family="y")]
        + [row(f"z{i}", {s: 0.1 * (-1) ** s for s in range(8)}, family="y") for i in range(6)]
    )
    assert crowded[0]["p_corrected"] == pytest.approx(7 * 2 / 256)  # 0.055: not below 0.05
    assert crowded[0]["n_min"] == 9
    assert crowded[0]["verdict"] == "inconclusive (too few seeds)"


def test_occurs_claims_test_the_fraction_of_seeds_against_one_half():
    r = decision.decide([row("o", {s: float(s < 20) for s in range(24)}, null=0.5, band=None, kind="occurs")])[0]
    assert (r["k"], r["against"]) == (20, 4)
    assert r["summary"] == pytest.approx(20 / 24)
    assert r["verdict"] == "reproduced"
    rare = decision.decide([row("o", {s: float(s < 2) for s in range(24)}, null=0.5, band=None, kind="occurs")])[0]
    assert rare["verdict"] == "contradicted"


def test_not_tested_rows_have_no_family():
    r = decision.decide([dict(name="t", family=None)])[0]
    assert r["verdict"] == "not tested"


def test_bootstrap_interval_needs_two_seeds():
    assert all(math.isnan(x) for x in decision.bootstrap_interval([0.3]))
    low, high = decision.bootstrap_interval([0.1, 0.2, 0.3, 0.4], resamples=500)
    assert 0.1 <= low <= high <= 0.4


# --- matched windows ----------------------------------------------------------------------------------------

def test_matched_windows_do_not_extrapolate_where_a_straight_line_does():
    """Regular pairs only in generations 0-400, chaotic ones from 300 on; the outcome depends on the generation
    alone (flat, then rising from 1,000) and not on the label. The straight-line adjustment reads the rise as a
    label effect; within the one window where both labels occur, there is none."""
    gens = list(range(0, 500, 10)) + list(range(300, 10000, 10))
    labels = ["regular"] * 50 + ["chaotic"] * len(range(300, 10000, 10))
    outcome = lambda g: 0.0 if g < 1000 else (g - 1000) / 9000
    ys = [outcome(g) for g in gens]
    linear = windows.linear_effect(gens, labels, ys)
    matched = windows.matched_effect(gens, labels, ys, width=500)
    assert abs(linear) > 0.05
    assert matched["effect"] == pytest.approx(0.0)
    assert [w["window"] for w in matched["windows"]] == [[0, 500]]
    assert (matched["regular_pairs"], matched["chaotic_pairs"]) == (50, 20)


def test_matched_effect_weights_windows_and_needs_enough_pairs():
    # window 0: 2 regular (0), 2 chaotic (1): d = 1, w = 1; window 1: 4 regular (0), 4 chaotic (0.5): d = 0.5, w = 2
    gens = [0, 10, 20, 30, 500, 510, 520, 530, 540, 550, 560, 570, 1000]
    labels = ["regular", "regular", "chaotic", "chaotic"] + ["regular"] * 4 + ["chaotic"] * 4 + ["chaotic"]
    ys = [0, 0, 1, 1] + [0] * 4 + [0.5] * 4 + [9.0]  # the last is alone in its window: not matched
    r = windows.matched_effect(gens, labels, ys, width=500)
    assert r["effect"] == pytest.approx((1 * 1 + 2 * 0.5) / 3)
    assert (r["regular_pairs"], r["chaotic_pairs"]) == (6, 6)
    short = windows.matched_effect(gens, labels, ys, width=500, min_pairs=7)
    assert math.isnan(short["effect"]) and "6 regular and 6 chaotic" in short["why"]


def test_a_seed_whose_labels_share_no_window_is_undefined():
    gens = list(range(0, 500, 10)) + list(range(1000, 2000, 10))
    labels = ["regular"] * 50 + ["chaotic"] * 100
    r = windows.matched_effect(gens, labels, np.ones(150), width=500)
    assert math.isnan(r["effect"]) and r["windows"] == []


def test_two_groups_of_runs_decide_by_the_same_words():
    # 8 runs each, completely separated: exact two-sided p = 2 / C(16, 8); in a family of 6 still significant
    low, high = [1.0 + 0.01 * i for i in range(8)], [2.0 + 0.01 * i for i in range(8)]
    row = lambda name, g, r, band=0.1: dict(name=name, family="s", null=0.0, band=band,
                                            **decision.summarise_two_groups(g, r, direction=1, resamples=500))
    rows = decision.decide([row("below", low, high), row("same", high, high), row("few", low[:3], high[:3])]
                           + [row(f"x{i}", high, high) for i in range(3)])
    words = {r["name"]: r["verdict"] for r in rows}
    assert rows[0]["p"] == pytest.approx(2 / 12870)
    assert rows[0]["summary"] == pytest.approx(-1.0) and words["below"] == "contradicted"  # below the null of 0
    assert words["same"] == "no effect" and words["few"] == "inconclusive (too few seeds)"
    lower = decision.decide([dict(name="l", family="t", null=0.0, band=0.1,
                                  **decision.summarise_two_groups(low, high, direction=-1, resamples=500))])[0]
    assert lower["verdict"] == "reproduced"  # the paper's direction is "lower"
    assert decision.two_group_n_min(6) == 5 and 2 / math.comb(10, 5) < 0.05 / 6 <= 2 / math.comb(8, 4)


# --- the two-sample tests against oracles computed here, by enumeration ------------------------------------------

def enumerated_p(x, y) -> float:
    """The two-sided permutation p of the midrank sum, by listing every one of the C(n, len(x)) relabellings
    of the pooled values (ties given the mean of the ranks they span), with no scipy call."""
    from itertools import combinations

    pooled = list(x) + list(y)
    order = sorted(pooled)
    rank = {v: (order.index(v) + 1 + len(order) - order[::-1].index(v)) / 2 for v in pooled}  # midranks
    ranks = [rank[v] for v in pooled]
    centre = len(x) * (len(pooled) + 1) / 2
    observed = abs(sum(ranks[:len(x)]) - centre)
    splits = list(combinations(range(len(pooled)), len(x)))
    extreme = sum(abs(sum(ranks[i] for i in chosen) - centre) >= observed - 1e-9 for chosen in splits)
    return extreme / len(splits)


def test_the_rank_test_is_the_enumerated_exact_p_with_and_without_ties():
    # no ties: 4 against 4 completely separated, 2 of the C(8, 4) = 70 relabellings as extreme: p = 2/70
    assert decision.rank_test([5, 6, 7, 8], [1, 2, 3, 4])["p"] == pytest.approx(2 / 70)
    assert enumerated_p([5, 6, 7, 8], [1, 2, 3, 4]) == pytest.approx(2 / 70)
    x, y = [1.0, 1.0, 2.0, 3.0], [1.0, 4.0, 5.0, 6.0]  # three values tied at 1
    r = decision.rank_test(x, y)
    assert r["method"] == "exact permutation of midranks (ties)"
    assert r["p"] == pytest.approx(enumerated_p(x, y))
    # by hand: midranks 2, 2, 2, 4, 5, 6, 7, 8, x's sum 13, the null's centre 18; sums <= 13: {2,2,2,4}, {2,2,2,5},
    # {2,2,2,6}, {2,2,2,7} and the 3 ways of {2,2,4,5}; sums >= 23: {5,6,7,8}, {4,6,7,8}, {4,5,7,8}, {4,5,6,8} and
    # the 3 ways of {2,6,7,8}: 14 of 70
    assert enumerated_p(x, y) == pytest.approx(14 / 70)


def test_two_groups_with_ties_take_the_permutation_p_and_count_their_undefined_runs():
    group, reference = [1.0, 1.0, 2.0, 3.0, float("nan")], [1.0, 4.0, 5.0, 6.0]
    r = decision.summarise_two_groups(group, reference, direction=-1, resamples=200)
    assert r["p"] == pytest.approx(enumerated_p(group[:4], reference))  # not the untied exact p of scipy's default
    assert r["undefined"] == dict(group=1, reference=0) and r["defined"] == 4
    assert r["summary"] == pytest.approx(1.5 - 4.5)


def test_a_label_confounded_with_the_generation_has_no_effect_but_undefined():
    from tt_jax.study import sums
    from tt_jax.turn_taking.study import claims

    rows = [dict(generation=0, label_majority="regular", y=1.0), dict(generation=0, label_majority="regular", y=2.0),
            dict(generation=1000, label_majority="chaotic", y=3.0),
            dict(generation=1000, label_majority="chaotic", y=5.0)]
    X = [[1, r["generation"] / 1000, r["label_majority"] == "chaotic"] for r in rows]
    assert np.linalg.matrix_rank(np.asarray(X, float)) == 2  # the oracle: numpy's SVD rank
    with pytest.raises(ValueError, match="rank-deficient"):
        sums.least_squares(X, [r["y"] for r in rows])
    assert math.isnan(claims.label_effect(rows, lambda r: r["y"]))
    rows.append(dict(generation=500, label_majority="chaotic", y=4.0))  # a third generation: defined again
    assert math.isfinite(claims.label_effect(rows, lambda r: r["y"]))


def test_a_measure_undefined_on_too_many_seeds_is_its_own_word_where_the_plan_registers_it():
    # 8 seeds measured, 2 defined: enough seeds (n_min 6 for a family of 1), too few defined
    effects = {s: (0.3 if s < 2 else None) for s in range(8)}
    row = dict(name="r", family="f", null=0.0, band=0.1, measured=8, **decision.summarise(effects, resamples=200))
    assert decision.decide([dict(row)])[0]["verdict"] == "inconclusive (too few seeds)"  # the older plans' words
    assert decision.decide([dict(row)], undefined_word=True)[0]["verdict"] == decision.UNDEFINED
    few = dict(row, measured=3)  # 3 seeds measured: too few seeds, whatever is defined
    assert decision.decide([few], undefined_word=True)[0]["verdict"] == "inconclusive (too few seeds)"


def test_the_words_are_one_enum_whose_members_are_their_text():
    import json

    from tt_jax.study import forest, sequential
    from tt_jax.study.words import Word

    assert decision.WORDS == tuple(Word) and set(sequential.DECIDED) <= set(Word)
    read_back = json.loads(json.dumps([Word.NO_EFFECT]))[0]  # a plain str, as results.json gives it
    assert read_back == Word.NO_EFFECT and forest.WORD_COLOURS[read_back] == forest.WORD_COLOURS[Word.NO_EFFECT]
    assert f"{Word.TOO_FEW}" == str(Word.TOO_FEW) == "inconclusive (too few seeds)"
    said = decision.word(0.001, 9, against=1, seeds_defined=10, interval=[0.1, 0.3], null=0.0, band=0.05, m=1)
    assert said is Word.REPRODUCED
