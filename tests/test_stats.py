"""The seed-level statistics of the claims table (tt_jax.turn_taking.study.claims, tt_jax.study.stats), and the
statistics helpers of tt_jax.study.stats and evidence checked against independent oracles: values computed by
hand from the textbook formulas, and exact p-values enumerated here relabelling by relabelling (the helpers call
scipy, so a test against the same scipy call could not catch a wrong call). The verdict words are
tt_jax.study.decision's alone (tests/test_decision.py)."""

import itertools

import math

import numpy as np
import pytest
from scipy import stats as sps

from tt_jax.study import decision, stats
from tt_jax.turn_taking.study import claims, evidence


def test_the_label_effect_holds_the_generation_fixed():
    """Chaotic pairs are late and the outcome rises with the generation: the naive difference of means is
    confounded; the fit on generation and label recovers the label's own effect."""
    rng = np.random.default_rng(0)
    rows = []
    for g in range(0, 10000, 100):
        chaotic = g > 3000 and rng.random() < 0.9 or rng.random() < 0.05
        y = 0.5 * g / 1000 + (0.3 if chaotic else 0.0)
        rows.append(dict(generation=g, label_majority="chaotic" if chaotic else "regular", y=y))
    naive = (np.mean([r["y"] for r in rows if r["label_majority"] == "chaotic"])
             - np.mean([r["y"] for r in rows if r["label_majority"] == "regular"]))
    assert naive > 1.0
    assert claims.label_effect(rows, lambda r: r["y"]) == pytest.approx(0.3, abs=1e-9)
    no_regular = [dict(r, label_majority="chaotic") for r in rows]
    assert math.isnan(claims.label_effect(no_regular, lambda r: r["y"]))


def test_order_auc_and_the_block_bootstrap():
    rows = [dict(generation=g, label_majority="regular" if g < 2000 else "chaotic") for g in range(0, 10000, 100)]
    assert claims.order_auc(rows) == pytest.approx(0.5)
    assert claims.order_auc([dict(r, label_majority="chaotic") for r in rows]) != claims.order_auc(rows)
    assert math.isnan(claims.order_auc([dict(r, label_majority="chaotic") for r in rows]))
    # blocks of one lineage: a statistic constant within blocks but varying between them
    values = [dict(generation=g, v=float(g // 1000 % 2)) for g in range(0, 10000, 100)]
    low, high = stats.block_bootstrap(values, lambda rs: np.mean([r["v"] for r in rs]), block=10)
    assert low < 0.5 < high and high - low > 0.4  # resampling single rows would give about 0.2
    flat = [dict(generation=g, v=1.0) for g in range(0, 1000, 100)]
    assert stats.block_bootstrap(flat, lambda rs: np.mean([r["v"] for r in rs])) == [1.0, 1.0]


def test_fisher_is_scipys():
    out = stats.fisher_exact(30, 100, k0=2, n0=30)
    ref = sps.fisher_exact([[30, 70], [2, 28]], alternative="greater")
    assert out["p"] == pytest.approx(ref.pvalue) and out["odds_ratio"] == pytest.approx(ref.statistic)


def test_claim_rows_carry_per_seed_effects_and_the_decision_rules_sign_test_but_no_word():
    seeds = {s: [dict(generation=g, label_majority="regular" if g < 500 else "chaotic") for g in range(0, 2000, 100)]
             for s in range(8)}
    seeds[7] = [dict(r, label_majority="chaotic") for r in seeds[7]]  # no regular pair: undefined
    row = claims.claim("order", "4.1", "paper", "measure", seeds, claims.order_auc)
    assert (row["k"], row["n"], row["seeds"], row["undefined"]) == (7, 7, 8, [7])
    assert row["p"] == pytest.approx(sps.binomtest(7, 7, 0.5, alternative="two-sided").pvalue)
    assert "verdict" not in row
    assert row["per_seed"][7]["ci95"] is None and row["per_seed"][0]["ci95"] is not None
    table = claims.markdown_table([row, claims.not_tested("x", "4.1", "paper", "why")])
    assert "verdict" not in table and table.splitlines()[2].endswith("| 7 of 7 | 0.016 |")


def test_rounding_counts_and_majority():
    assert evidence.majority_label("chaotic", ["regular", "regular", "chaotic", "regular"]) == "regular"
    assert evidence.majority_label("chaotic", ["regular", "regular", "chaotic", "chaotic"]) == "chaotic"
    rows = {0: [dict(label="chaotic", labels_rounding=["chaotic"] * 4, label_majority="chaotic"),
                dict(label="chaotic", labels_rounding=["regular", "chaotic", "chaotic", "chaotic"],
                     label_majority="chaotic"),
                dict(label="regular", labels_rounding=["no turn-taking"] * 4, label_majority="no turn-taking"),
                dict(label="no turn-taking", labels_rounding=["no turn-taking"] * 3 + ["chaotic"],
                     label_majority="no turn-taking")]}
    total = claims.rounding(rows)["total"]
    assert total["turn_taking_label_changes"] == 2 and total["regular_chaotic_label_changes"] == 1
    assert total["majority_differs"] == 1 and total["turn_taking_pairs"] == 3


def test_coupling_claims_on_a_made_up_matrix():
    G = 4
    tt = np.zeros((G, G), int)
    np.fill_diagonal(tt, 1)  # only the original pairs take turns
    switches = np.where(np.eye(G, dtype=bool), 20.0, 1.0)  # one switch: still "chasing" (at most one)
    switches[1, 2] = 3.0  # a chaotic x chaotic coupling that exchanges
    distance = np.abs(np.subtract.outer(np.arange(G), np.arange(G))).astype(float)
    tt[0, 1] = tt[1, 0] = 1  # the nearest neighbours in genome space collaborate
    rows = {0: [dict(generation=g, label_majority=lab) for g, lab in
                zip(range(G), ["regular", "chaotic", "chaotic", "chaotic"])]}
    sup = {0: dict(coupling=dict(turn_taking=tt, switches=switches, genome_distance_b=distance))}
    out = claims.coupling_claims(rows, sup)[0]
    assert out["original_minus_new"] == pytest.approx(1.0 - 2 / 12)
    assert out["distance_rho"] < 0
    assert out["chase_mixed"] == 1.0 and out["mixed_pairings"] == 6
    assert out["chase_chaotic"] == pytest.approx(5 / 6) and out["chase_excess"] == pytest.approx(1 / 6)


# --- the helpers against oracles ------------------------------------------------------------------------------

def test_wilson_interval_matches_the_textbook_formula():
    low, high = stats.wilson_interval(5, 17)
    assert (round(low, 3), round(high, 3)) == (0.133, 0.531)
    # by hand: p = 5/17, z = 1.959964; centre (p + z^2/34) / (1 + z^2/17), half z sqrt(p q / 17 + z^2 / 1156) / (...)
    z, p, n = 1.959964, 5 / 17, 17
    centre, half = (
        (p + z * z / (2 * n)) / (1 + z * z / n),
        z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n),
    )
    assert (low, high) == pytest.approx((centre - half, centre + half), abs=1e-6)
    assert stats.wilson_interval(0, 10)[0] == 0.0 and stats.wilson_interval(10, 10)[1] == 1.0
    assert all(math.isnan(x) for x in stats.wilson_interval(0, 0))
    with pytest.raises(ValueError):
        stats.wilson_interval(4, 3)


def test_auc_and_mann_whitney_by_hand():
    assert stats.auc([3, 4, 5], [0, 1, 2]) == 1.0
    assert stats.auc([0, 1], [2, 3]) == 0.0
    assert stats.auc([1, 1], [1, 1]) == 0.5
    assert stats.auc([2, 0], [1]) == 0.5
    assert math.isnan(stats.auc([], [1]))
    # x = 1..5 against y = 6..10: U = 0, mu = 12.5, sigma^2 = 25 x 11 / 12 = 22.9167, z = (12.5 - 0.5) / 4.7871 =
    # 2.5067, p = erfc(z / sqrt 2) = 0.012186
    assert stats.mann_whitney_u([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]) == 0.0
    assert stats.mann_whitney_p([1, 2, 3, 4, 5], [6, 7, 8, 9, 10]) == pytest.approx(0.012186, abs=1e-6)
    # with ties: x = (1, 2, 2, 4), y = (2, 3, 5, 6, 7): U = 0 + 0.5 + 0.5 + 2 = 3, mu = 10, the value 2 tied 3
    # times: sigma^2 = 20 / 12 (10 - 24 / 72) = 16.111, z = (7 - 0.5) / 4.0139 = 1.6194, p = 0.10536
    x, y = [1, 2, 2, 4], [2, 3, 5, 6, 7]
    assert stats.mann_whitney_u(x, y) == 3.0 and stats.mann_whitney_u(y, x) == 17.0
    assert stats.u_moments(x, y) == pytest.approx((10.0, 20 / 12 * (10 - 24 / 72)))
    assert stats.mann_whitney_p(x, y) == pytest.approx(0.10536, abs=1e-5)
    assert stats.mann_whitney_p(x, y, continuity=False) == pytest.approx(0.08117, abs=1e-5)  # z = 7 / 4.0139
    assert stats.mann_whitney_p([1, 1], [1, 1]) == 1.0
    assert math.isnan(stats.mann_whitney_p([], [1.0]))
    # one-sided, x below y: U(y > x) = 17, z = (17 - 10 - 0.5) / 4.0139 = 1.6194, p = Phi(-z) = 0.05268
    one = evidence.one_sided_mann_whitney(x, y)
    assert one["p"] == pytest.approx(0.05268, abs=1e-5) and one["auc"] == pytest.approx(17 / 20)
    assert math.isnan(evidence.one_sided_mann_whitney([], y)["p"])


def _relabellings(pos, neg):
    """|AUC - 1/2| of every relabelling of the pooled scores into groups of len(pos) and len(neg)."""
    pooled = np.concatenate([pos, neg])
    out = []
    for chosen in itertools.combinations(range(len(pooled)), len(pos)):
        rest = [i for i in range(len(pooled)) if i not in chosen]
        a, b = pooled[list(chosen)], pooled[rest]
        u = sum((ai > bj) + 0.5 * (ai == bj) for ai in a for bj in b)
        out.append(abs(u / (len(a) * len(b)) - 0.5))
    return np.asarray(out)


def test_the_auc_permutation_p_is_the_enumerated_one():
    """With ties: C(9, 5) = 126 relabellings, each scored by brute force here; the helper enumerates them too."""
    pos, neg = np.array([2, 3, 5, 6, 7.0]), np.array([1, 2, 2, 4.0])
    distances = _relabellings(pos, neg)
    observed = abs(17 / 20 - 0.5)
    exact = np.mean(distances >= observed - 1e-12)
    assert stats.auc_permutation_p(pos, neg, permutations=4000) == pytest.approx(exact, rel=1e-9)
    # too many relabellings to enumerate (C(30, 15)): random ones, (k + 1) / (permutations + 1), near the normal p
    rng = np.random.default_rng(4)
    a, b = rng.normal(0.6, 1, 15), rng.normal(0, 1, 15)
    p = stats.auc_permutation_p(a, b, permutations=4000, seed=1)
    assert p * 4001 == pytest.approx(round(p * 4001))
    assert p == pytest.approx(stats.mann_whitney_p(a, b), abs=0.03)
    assert math.isnan(stats.auc_permutation_p([], [1.0])) and math.isnan(stats.auc_permutation_p([2.0], [1.0, 0.0]))


def test_the_stratified_test_sums_the_strata():
    rng = np.random.default_rng(1)
    x, y = rng.integers(0, 8, 23).astype(float), rng.integers(2, 10, 31).astype(float)  # with ties
    # one stratum: van Elteren's test is the one-sided Mann-Whitney test
    assert (evidence.stratified_mann_whitney([(x, y)])["p"]
            == pytest.approx(evidence.one_sided_mann_whitney(x, y)["p"], rel=1e-9))
    # two strata: the sum of the strata's deviations over the root of the summed variances, one correction
    x2, y2 = rng.normal(0, 1, 12), rng.normal(0.5, 1, 9)
    dev = sum(stats.mann_whitney_u(b, a) - len(a) * len(b) / 2 for a, b in ((x, y), (x2, y2)))
    var = sum(stats.u_moments(a, b)[1] for a, b in ((x, y), (x2, y2)))
    z = (dev - 0.5) / math.sqrt(var)
    assert evidence.stratified_mann_whitney([(x, y), (x2, y2)])["p"] == pytest.approx(0.5 * math.erfc(z / math.sqrt(2)))
    assert math.isnan(evidence.stratified_mann_whitney([([], y)])["p"])


def test_spearman_by_enumeration_and_against_the_t_approximation():
    # x = 1..4, y = (1, 2, 4, 3): rho = 1 - 6 sum d^2 / (n (n^2 - 1)) = 1 - 12 / 60 = 0.8; of the 24 re-pairings,
    # |rho| >= 0.8 where sum d^2 <= 2 (the identity and 3 adjacent swaps) or >= 18 (their 4 mirror images): 8 / 24
    out = stats.spearman([1, 2, 3, 4], [1, 2, 4, 3], permutations=2000)
    assert out["rho"] == pytest.approx(0.8) and out["p"] == pytest.approx(1 / 3) and out["n"] == 4
    rng = np.random.default_rng(2)
    x = rng.normal(size=40)
    y = 0.2 * x + rng.normal(size=40)  # a weak correlation: two-sided p = 0.24, so a one-sided p would show
    ref = sps.spearmanr(x, y).pvalue  # the t approximation: another method than the permutations
    assert 0.15 < ref < 0.35
    assert stats.spearman(x, y, permutations=4000)["p"] == pytest.approx(ref, abs=0.03)
    with_nan = stats.spearman(np.append(x, np.nan), np.append(y, 1.0))
    assert with_nan["n"] == 40 and math.isnan(with_nan["p"])
    assert math.isnan(stats.spearman_rho([1, 2, 3], [5, 5, 5])) and math.isnan(stats.spearman_rho([1, 2], [1, 2]))


def test_the_sign_test_by_hand():
    # two-sided exact binomial p against 1/2: 8 of 8: 2 / 2^8; 6 of 8: 2 (28 + 8 + 1) / 256; 0 of 5: 2 / 32;
    # 3 of 7: the middle, 1
    for (k, n), p in {(8, 8): 2 / 256, (6, 8): 74 / 256, (0, 5): 2 / 32, (3, 7): 1.0}.items():
        effects = {i: 1.0 if i < k else -1.0 for i in range(n)}
        assert decision.sign_test(effects)["p"] == pytest.approx(p, rel=1e-12)
    assert math.isnan(decision.sign_test({0: 0.0})["p"])  # a tie only: n = 0


def test_bootstrap_median():
    rng = np.random.default_rng(0)
    v = rng.normal(5.0, 1.0, 400)
    median, low, high = stats.bootstrap_median(v)
    assert median == np.median(v) and low < median < high and high - low < 0.4
    assert stats.bootstrap_median([1.0, np.nan, 3.0])[0] == 2.0
    assert stats.bootstrap_median([1.0, np.inf, np.inf])[0] == np.inf
    assert stats.bootstrap_median([1.0, np.inf, np.inf, np.inf], seed=1)[2] == np.inf  # no interpolation into inf
    assert all(math.isnan(x) for x in stats.bootstrap_median([np.nan]))
    one = stats.bootstrap_median([3.0, np.nan])  # one value: its median, but no spread to speak of
    assert one[0] == 3.0 and all(math.isnan(x) for x in one[1:])


def test_bootstrap_median_interval_is_95_percent():
    """The interval covers the true median in about 95 % of samples, not 90 %."""
    rng = np.random.default_rng(3)
    covered = 0
    for i in range(500):
        v = rng.normal(size=60)
        _, low, high = stats.bootstrap_median(v, resamples=400, seed=i)
        covered += low <= 0.0 <= high
    assert 0.925 < covered / 500 < 0.975  # measured 0.944; a 90 % interval gives 0.91 here
    ref = sps.bootstrap((v,), np.median, method="percentile", n_resamples=4000, random_state=0).confidence_interval
    _, low, high = stats.bootstrap_median(v, resamples=4000)
    assert low == pytest.approx(ref.low, abs=0.1) and high == pytest.approx(ref.high, abs=0.1)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_rounding_replays_reproduce_the_labels_and_keep_robust_ones():
    """The replays with no offset give the original game's switches, share and lambda; with the +-1e-6 rad
    offsets, the fixture's pairs (chosen far from every threshold) keep their labels."""
    from pathlib import Path

    import jax
    import jax.numpy as jnp

    from tt_jax.turn_taking.config import Config

    pairs = np.load(Path(__file__).parent / "fixtures" / "turn_taking_pairs.npz")
    a, b = pairs["a"], pairs["b"]
    keys = jax.random.split(jax.random.PRNGKey(0), len(a))
    lam, switches, share = (np.asarray(x)[:, 0] for x in evidence._rounding_replays(
        jnp.asarray(a), jnp.asarray(b), keys, jnp.zeros((1, 2)), Config(), 1000, 200))
    np.testing.assert_array_equal(switches, pairs["switches"])
    np.testing.assert_allclose(share, pairs["turn_share_a"], rtol=1e-6)
    np.testing.assert_allclose(lam, pairs["lyapunov"], atol=3e-3)
    labels = evidence.rounding_labels(a, b, Config(), 1000, 200, 0.01)
    assert [set(x) for x in labels] == [{str(label)} for label in pairs["label"]]


def test_merge_reads_adaptability_from_the_right_axes_and_breaks_by_majority_of_cases():
    rows = [dict(generation=g, label="chaotic") for g in (0, 100, 200)]
    tt = np.array([[1, 1, 1], [0, 1, 0], [0, 0, 1]])  # A_0 takes turns with every B; B_0 only with its own A
    supplement = dict(
        generations=[0, 100, 200],
        pairs=[dict(generation=g, label_majority="chaotic") for g in (0, 100, 200)],
        coupling=dict(turn_taking=tt, turn_taking_noisy=tt.T),
    )
    # two assessable t0 x 2 repeats per pair; pair 0 fails 3 of 4 cases, pair 1 fails 2 of 4 (a tie: not broken)
    recovered = np.ones((2, 6, 2, 1, 2), bool)  # [pairs, targets, times, strengths, repeats]
    recovered[0, 0, 0, 0, :] = False
    recovered[0, 0, 1, 0, 0] = False
    recovered[1, 0, 0, 0, :] = False
    perturbations = dict(generations=[0, 100], strengths=[1.0], targets=["trail", "blip", "noise", "heading",
                                                                          "open_loop", "senses"],
                         assessable=[[True, True], [True, True]],
                         virtual=dict(recovered=recovered), live=dict(recovered=np.ones_like(recovered)))
    merged = claims.merge(rows, supplement, perturbations)
    assert [r["adaptability_tt_a"] for r in merged] == [1.0, 0.0, 0.0]
    assert [r["adaptability_tt_b"] for r in merged] == [0.0, 0.5, 0.5]
    assert [r["adaptability_tt_noisy_a"] for r in merged] == [0.0, 0.5, 0.5]
    assert merged[0]["broken_trail_virtual"] is True and merged[1]["broken_trail_virtual"] is False
    assert merged[0]["broken_blip_virtual"] is False and merged[0]["broken_trail_live"] is False
    assert "broken_trail_virtual" not in merged[2]  # not a turn-taking pair: not perturbed


def test_the_block_bootstrap_of_independent_rows_is_scipys_95_percent_interval():
    """With blocks of one row, the block bootstrap is the ordinary percentile bootstrap (scipy's)."""
    rng = np.random.default_rng(5)
    v = rng.normal(size=200)
    rows = [dict(generation=i, v=x) for i, x in enumerate(v)]
    ours = stats.block_bootstrap(rows, lambda rs: np.mean([r["v"] for r in rs]), block=1, resamples=4000)
    ref = sps.bootstrap((v,), np.mean, method="percentile", n_resamples=4000, random_state=0).confidence_interval
    assert ours == pytest.approx([ref.low, ref.high], abs=0.008)  # a 90 % interval would be 0.02 inside


def test_the_untied_u_distribution_is_the_enumerated_one():
    for m, n in ((3, 4), (5, 5), (2, 7)):
        counts = np.zeros(m * n + 1)
        for chosen in itertools.combinations(range(m + n), m):  # x's ranks among the pooled 0 ... m + n - 1
            counts[sum(rank - i for i, rank in enumerate(chosen))] += 1  # U: the y's below each x
        assert stats.u_distribution(m, n) == pytest.approx(counts / counts.sum())


def test_the_moses_interval_is_the_set_of_shifts_the_exact_test_does_not_reject():
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, y = rng.normal(0, 1, 7), rng.normal(0, 1, 9)
        low, high = stats.moses_interval(x, y, 0.95)
        d = np.sort(np.subtract.outer(x, y).ravel())
        for shift in (d[1:] + d[:-1]) / 2:  # between neighbouring differences: no ties with the shifted values
            kept = sps.mannwhitneyu(x - shift, y, method="exact").pvalue > 0.05
            assert kept == (low < shift < high)
    # 3 against 3: the smallest tail is 1 / C(6, 3) = 0.05, so no 95 % interval exists (k = 0), but a 90 % one does
    assert np.isnan(stats.moses_interval([1, 2, 3], [4, 5, 6], 0.95)).all()
    assert stats.moses_interval([1, 2, 3], [4, 5, 6], 0.9) == [-5.0, -1.0]


def test_the_midrank_sum_p_is_the_enumerated_permutation_p_with_ties():
    rng = np.random.default_rng(1)
    for _ in range(10):
        x, y = np.round(rng.normal(0, 1, 6)), np.round(rng.normal(0.5, 1, 7), 1)
        ranks = sps.rankdata(np.concatenate([x, y]))
        full = sps.permutation_test((ranks[:6], ranks[6:]), lambda a, b, axis: np.sum(a, axis=axis),
                                    permutation_type="independent", alternative="two-sided", vectorized=True,
                                    n_resamples=np.inf)
        assert stats.midrank_sum_p(x, y) == pytest.approx(min(1.0, full.pvalue), abs=1e-12)
        assert stats.midrank_sum_p(y, x) == pytest.approx(stats.midrank_sum_p(x, y), abs=1e-12)
    assert np.isnan(stats.midrank_sum_p([], [1.0]))


def test_the_sign_test_and_the_error_rates_bound_are_scipys():
    sign_p, proportion_upper = stats.sign_p, stats.proportion_upper
    assert sign_p(9, 10) == pytest.approx(sps.binomtest(9, 10, 0.5).pvalue, abs=0) and math.isnan(sign_p(0, 0))
    assert sign_p(0, 6) == sign_p(6, 6) == pytest.approx(2 / 64)
    assert proportion_upper(0, 100) == pytest.approx(1 - 0.025 ** (1 / 100))  # Clopper-Pearson at 0 of n


def test_the_two_sample_bootstrap_resamples_each_group_within_itself():
    """Against resampling by hand: x's draws then y's, from one generator, for a difference of medians all at once
    and for a joint statistic (the Hodges-Lehmann shift) resample by resample; the shift's interval is the one
    the decision's comparison rows carry."""
    x, y = np.array([1.0, 4.0, 2.5, 8.0, 3.0]), np.array([0.5, 1.5, 2.0, 0.0])
    rng = np.random.default_rng(3)
    by_hand = (np.median(x[rng.integers(0, 5, (500, 5))], axis=1) - np.median(y[rng.integers(0, 4, (500, 4))], axis=1))
    assert stats.two_sample_bootstrap(x, y, resamples=500, seed=3) == [float(np.quantile(by_hand, q))
                                                                      for q in (0.025, 0.975)]
    rng = np.random.default_rng(4)
    shifts = [decision.hodges_lehmann(x[rng.integers(0, 5, 5)], y[rng.integers(0, 4, 4)]) for _ in range(300)]
    interval = stats.two_sample_bootstrap(x, y, joint=decision.hodges_lehmann, resamples=300, seed=4,
                                          confidence=0.9)
    assert interval == [float(np.quantile(shifts, q)) for q in (0.05, 0.95)]
    row = decision.summarise_shift(dict(enumerate(x)), dict(enumerate(y, start=10)), seed=4, resamples=300,
                                   confidence=0.9)
    assert row["interval"] == interval and interval[0] < row["summary"] < interval[1]
