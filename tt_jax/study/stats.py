"""Small statistics helpers on scipy.stats, each with the conventions the analyses need (nan for an empty
group, undefined values skipped, inf kept as a censored value): Wilson score intervals of a proportion, the ROC
AUC as the Mann-Whitney U statistic over n1 n0 with its normal-approximation and permutation p-values, the
moments of U that the stratified test sums (the one formula scipy does not expose), percentile-bootstrap
intervals (of any statistic, and a median's), a block bootstrap for one lineage's sampled generations,
Spearman's rho, a median that skips undefined values, Fisher's exact test, and the exact null distributions of
two-sample rank statistics (Mann-Whitney U without ties, the midrank sum with ties) with the Moses interval of a
Hodges-Lehmann shift that the untied one gives. tests/test_stats.py checks them against hand-computed values
and full enumeration. None of them gives a verdict word: that is `tt_jax.study.decision`'s
alone."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import stats as sps


def sign_p(k: int, n: int) -> float:
    """The sign test's p: two-sided exact binomial of k successes in n at 1/2 (scipy's binomtest); nan for n = 0.
    The one binomial test of the package: the decision's sign test and the evidence pipeline both call it."""
    return float(sps.binomtest(int(k), int(n), 0.5, alternative="two-sided").pvalue) if n else float("nan")


def proportion_upper(count: int, n: int, confidence: float = 0.95) -> float:
    """The exact (Clopper-Pearson) upper limit of a proportion count / n at `confidence`, two-sided: the bound the
    simulated error rates quote."""
    return float(sps.binomtest(int(count), int(n)).proportion_ci(confidence).high)


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a proportion successes / n (scipy's binomtest(...).proportion_ci):
        (p + z^2 / 2n -+ z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n),   z = Phi^-1(1 - (1 - confidence) / 2).
    (nan, nan) for n = 0."""
    if n == 0:
        return float("nan"), float("nan")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, n], got {successes} of {n}")
    ci = sps.binomtest(int(successes), int(n)).proportion_ci(confidence, method="wilson")
    return float(ci.low), float(ci.high)


def mann_whitney_u(x, y) -> float:
    """U of x against y: the number of pairs (x_i, y_j) with x_i > y_j, ties counting one half (scipy's U1)."""
    return float(sps.mannwhitneyu(np.asarray(x, float), np.asarray(y, float), method="asymptotic").statistic)


def auc(positive_scores, negative_scores) -> float:
    """ROC AUC: the probability that a positive scores above a negative (ties one half), U / (n1 n0); nan if
    either group is empty."""
    n1, n0 = len(positive_scores), len(negative_scores)
    if n1 == 0 or n0 == 0:
        return float("nan")
    return mann_whitney_u(positive_scores, negative_scores) / (n1 * n0)


def u_moments(x, y) -> tuple[float, float]:
    """Mean and tie-corrected variance of U (x against y) under the null, which the stratified test sums over
    strata (scipy's mannwhitneyu computes them but does not return them):
        mu = n1 n0 / 2,  sigma^2 = n1 n0 / 12 ((n + 1) - sum_k (t_k^3 - t_k) / (n (n - 1)))."""
    n1, n0 = len(x), len(y)
    n = n1 + n0
    _, ties = np.unique(np.concatenate([np.asarray(x, float), np.asarray(y, float)]), return_counts=True)
    tie_term = float(np.sum(ties.astype(float) ** 3 - ties)) / (n * (n - 1)) if n > 1 else 0.0
    return n1 * n0 / 2, n1 * n0 / 12 * ((n + 1) - tie_term)


def mann_whitney_p(x, y, continuity: bool = True) -> float:
    """Two-sided p-value of U (x against y) by the normal approximation with the tie correction (scipy's
    mannwhitneyu, method "asymptotic"): z = (|U - mu| - 1/2) / sigma (the 1/2 with `continuity`). nan if either
    group is empty, 1 if every value is tied (no ordering to test)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) == 0 or len(y) == 0:
        return float("nan")
    if np.ptp(np.concatenate([x, y])) == 0:  # scipy's z is 0 / 0 there without the continuity correction
        return 1.0
    return float(sps.mannwhitneyu(x, y, alternative="two-sided", method="asymptotic",
                                  use_continuity=continuity).pvalue)


def auc_permutation_p(positive_scores, negative_scores, permutations: int = 2000, seed: int = 0) -> float:
    """Two-sided permutation p-value of the AUC against 1/2: the share of relabellings whose |AUC - 1/2| is at
    least the observed one (scipy's permutation_test: every relabelling where there are at most `permutations`,
    else that many random ones with the observed one counted, (k + 1) / (permutations + 1)). nan for a group of
    fewer than 2: scipy's test needs two, and one score against the rest ranks one case, not a tendency."""
    pos, neg = np.asarray(positive_scores, float), np.asarray(negative_scores, float)
    if len(pos) < 2 or len(neg) < 2:
        return float("nan")
    n1, n0 = len(pos), len(neg)
    rank = sps.rankdata(np.concatenate([pos, neg]))  # U = R1 - n1 (n1 + 1) / 2, midranks for ties

    def distance(r1, r0, axis):  # |AUC - 1/2| from the positives' rank sum
        return np.abs((np.sum(r1, axis=axis) - n1 * (n1 + 1) / 2) / (n1 * n0) - 0.5)

    result = sps.permutation_test((rank[:n1], rank[n1:]), distance, permutation_type="independent",
                                  alternative="greater", vectorized=True, n_resamples=permutations,
                                  rng=np.random.default_rng(seed))
    return float(result.pvalue)


def percentile_interval(draws, confidence: float = 0.95, *, method: str = "linear") -> list[float]:
    """The percentile interval of bootstrap draws: their (1 - confidence) / 2 and 1 - (1 - confidence) / 2
    quantiles (np.quantile's `method`; "inverted_cdf" does not interpolate, so an inf draw stays inf)."""
    alpha = (1 - confidence) / 2
    return [float(np.quantile(draws, alpha, method=method)), float(np.quantile(draws, 1 - alpha, method=method))]


def bootstrap_interval(values, statistic=np.median, *, resamples: int = 10_000, seed: int = 0,
                       confidence: float = 0.95, method: str = "linear") -> list[float]:
    """Percentile interval of statistic over resamples of the values with replacement (`percentile_interval`);
    [nan, nan] for fewer than 2 values: one value says nothing about the spread."""
    v = np.asarray(values, float)
    if len(v) < 2:
        return [float("nan"), float("nan")]
    rng = np.random.default_rng(seed)
    return percentile_interval(statistic(v[rng.integers(0, len(v), (resamples, len(v)))], axis=1), confidence,
                               method=method)


def bootstrap_median(values, confidence: float = 0.95, *, resamples: int = 2000, seed: int = 0):
    """(median, low, high): the sample median and its percentile-bootstrap interval (`bootstrap_interval`,
    undefined below 2 values). nan values are dropped ((nan, nan, nan) when none is left); inf stays, as a
    censored value larger than any other (a time to divergence that never came), so the median and its bounds
    may be inf: the quantiles do not interpolate."""
    v = np.asarray(values, float)
    v = v[~np.isnan(v)]
    if len(v) == 0:
        return float("nan"), float("nan"), float("nan")
    low, high = bootstrap_interval(v, np.median, resamples=resamples, seed=seed, confidence=confidence,
                                   method="inverted_cdf")
    return float(np.median(v)), low, high


def block_bootstrap(rows, statistic, *, block: int = 10, resamples: int = 1000, seed: int = 0,
                    confidence: float = 0.95) -> list[float]:
    """Percentile interval of statistic(rows) over resamples of whole blocks of `block` consecutive sampled
    generations (rows sorted by generation; blocks drawn with replacement, as many as the seed has). Keeps the
    dependence between neighbouring generations of one lineage inside a block. Resamples on which the statistic
    is undefined (nan) are dropped; [nan, nan] if more than half are."""
    rows = sorted(rows, key=lambda r: r["generation"])
    blocks = [rows[i:i + block] for i in range(0, len(rows), block)]
    if not blocks:
        return [float("nan"), float("nan")]
    rng = np.random.default_rng(seed)
    values = []
    for _ in range(resamples):
        chosen = rng.integers(0, len(blocks), len(blocks))
        values.append(statistic([r for i in chosen for r in blocks[i]]))
    values = np.asarray(values, float)
    values = values[~np.isnan(values)]
    if len(values) < resamples / 2:
        return [float("nan"), float("nan")]
    return percentile_interval(values, confidence)


def spearman(x, y, *, permutations: int = 0, seed: int = 0) -> dict:
    """Spearman's rank correlation rho of the pairs where both values are defined (scipy's spearmanr), n, and
    with `permutations` its two-sided permutation p: the share of re-pairings whose |rho| is at least the observed
    one (scipy's permutation_test; every re-pairing where there are at most that many, else that many random
    ones with the observed one counted; nan without). rho and p are nan below 3 pairs or when either variable is
    constant."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = ~(np.isnan(x) | np.isnan(y))
    x, y = x[keep], y[keep]
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return dict(n=len(x), rho=float("nan"), p=float("nan"))
    out = dict(n=len(x), rho=float(sps.spearmanr(x, y).statistic), p=float("nan"))
    if not permutations:
        return out
    rx, ry = sps.rankdata(x), sps.rankdata(y)
    ry = (ry - ry.mean()) / np.linalg.norm(ry - ry.mean())

    def size(r, axis):  # |Pearson's r| of x's ranks (re-paired along axis) with y's: |rho|
        r = np.moveaxis(r, axis, -1)
        r = r - r.mean(axis=-1, keepdims=True)
        return np.abs(r @ ry / np.linalg.norm(r, axis=-1))

    result = sps.permutation_test((rx,), size, permutation_type="pairings", alternative="greater",
                                  vectorized=True, n_resamples=permutations, rng=np.random.default_rng(seed))
    return dict(out, p=float(result.pvalue))


def spearman_rho(x, y) -> float:
    """Spearman's rho alone (`spearman`)."""
    return spearman(x, y)["rho"]


def median_or_nan(values) -> float:
    v = np.asarray([x for x in values if x is not None], float)
    v = v[~np.isnan(v)]
    return float(np.median(v)) if len(v) else float("nan")


def fisher_exact(k1: int, n1: int, *, k0: int, n0: int, alternative: str = "greater") -> dict:
    """Fisher's exact test of group 1's proportion k1/n1 against group 0's k0/n0 (scipy): by default one-sided,
    that group 1's exceeds group 0's; `alternative` "two-sided" for a difference either way."""
    if n1 == 0 or n0 == 0:
        return dict(odds_ratio=float("nan"), p=float("nan"))
    result = sps.fisher_exact([[k1, n1 - k1], [k0, n0 - k0]], alternative=alternative)
    return dict(odds_ratio=float(result.statistic), p=float(result.pvalue))


def two_sample_bootstrap(x, y, *, statistic=np.median, joint=None, resamples: int = 10_000, seed: int = 0,
                         confidence: float = 0.95) -> list[float]:
    """Percentile interval of statistic(x) - statistic(y) over resamples of each sample within itself, with
    replacement (x's resamples drawn first, then y's, from one generator): two independent groups' difference.
    With `joint`, a statistic of both resamples that is no difference of one-sample ones (the Hodges-Lehmann
    shift), its interval instead, each resample drawing x's values and then y's."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    rng = np.random.default_rng(seed)
    if joint is not None:
        draws = [joint(x[rng.integers(0, len(x), len(x))], y[rng.integers(0, len(y), len(y))])
                 for _ in range(resamples)]
    else:
        draws = (statistic(x[rng.integers(0, len(x), (resamples, len(x)))], axis=1)
                 - statistic(y[rng.integers(0, len(y), (resamples, len(y)))], axis=1))
    return percentile_interval(draws, confidence)


# --- exact null distributions of two-sample rank statistics ----------------------------------------------------

@lru_cache(maxsize=256)
def u_distribution(m: int, n: int) -> np.ndarray:
    """P(U = u), u = 0 ... m n, for two untied samples of m and n under the null (every one of the C(m + n, m)
    relabellings equally likely). The number of relabellings with U = u is the coefficient of q^u in the Gaussian
    binomial [m + n choose m]_q, built by its recurrence c(i, j) = c(i, j - 1) + q^j c(i - 1, j) (the last of the
    i + j pooled values is a y, which adds nothing to U, or an x, above all j y's). Read-only: it is cached."""
    if m < 0 or n < 0:
        raise ValueError(f"sample sizes must be >= 0, got {m} and {n}")
    rows = [np.ones(1)] * (n + 1)  # c(0, j) = 1 for every j
    for i in range(1, m + 1):
        new = [np.ones(1)]  # c(i, 0) = 1
        for j in range(1, n + 1):
            c = np.zeros(i * j + 1)
            left = new[j - 1]
            c[:len(left)] += left
            up = rows[j]
            c[j:j + len(up)] += up
            new.append(c)
        rows = new
    counts = rows[n]
    out = counts / counts.sum()
    out.setflags(write=False)
    return out


def moses_interval(x, y, confidence: float = 0.95) -> list[float]:
    """The exact distribution-free interval of the Hodges-Lehmann shift of x against y (Moses 1953; Lehmann,
    Nonparametrics, 1975, 2.6): [D_(k), D_(mn - k + 1)] of the m n sorted differences x_i - y_j, k the largest
    whole number with P(U <= k - 1) <= (1 - confidence) / 2 under the untied null (`u_distribution`). Covers a
    true location shift with probability at least `confidence`, exactly so for continuous values; with ties the
    closed interval covers it at least as often. [nan, nan] where no interval reaches `confidence` (k = 0: too
    few values) or a sample is empty."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    m, n = len(x), len(y)
    if m == 0 or n == 0:
        return [float("nan"), float("nan")]
    cdf = np.cumsum(u_distribution(m, n))
    # a relative 1e-12 keeps a tail that equals the level exactly (e.g. 1 / C(m + n, m)) from being lost to the
    # rounding of the cumulative sum
    k = int(np.sum(cdf <= (1 - confidence) / 2 * (1 + 1e-12)))
    if k == 0:
        return [float("nan"), float("nan")]
    d = np.sort(np.subtract.outer(x, y).ravel())
    return [float(d[k - 1]), float(d[m * n - k])]


def midrank_sum_p(x, y) -> float:
    """The two-sided exact p of the midrank sum of x among the pooled values, ties and all: the sum's exact
    distribution over every relabelling, by a dynamic program over the tie groups (a group of t values of doubled
    midrank r gives j of its values to x in C(t, j) ways, adding j r), and p = min(1, 2 min(P(S <= s), P(S >= s)))
    (scipy.stats.permutation_test's two-sided p, without its sampling). nan if a sample is empty."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) == 0 or len(y) == 0:
        return float("nan")
    if len(x) > len(y):
        x, y = y, x  # the same relabellings counted from the smaller side: a smaller table, the same p
    m = len(x)
    pooled = np.concatenate([x, y])
    doubled = np.rint(2 * sps.rankdata(pooled)).astype(int)  # midranks are halves: doubled they are whole
    observed = int(doubled[:m].sum())
    groups = np.unique(doubled, return_counts=True)
    top = int(doubled.sum())
    ways = np.zeros((m + 1, top + 1))  # ways[c, s]: relabellings of the groups so far with c values in x, sum s
    ways[0, 0] = 1.0
    for r, t in zip(*groups):
        r, t = int(r), int(t)
        if t == 1:  # in place: numpy reads an overlapping right-hand side before it writes
            ways[1:, r:] += ways[:m, :top + 1 - r]
            continue
        new = ways.copy()
        for j in range(1, min(t, m) + 1):
            new[j:, j * r:] += math.comb(t, j) * ways[:m + 1 - j, :top + 1 - j * r]
        ways = new
    dist = ways[m] / ways[m].sum()
    below, above = float(dist[:observed + 1].sum()), float(dist[observed:].sum())
    return min(1.0, 2 * min(below, above))
