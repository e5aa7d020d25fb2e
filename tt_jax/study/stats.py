"""Small statistics helpers. In NumPy, checked against scipy.stats in tests/test_stats.py: Wilson score intervals
of a proportion, the ROC AUC as the Mann-Whitney U statistic over n1 n0, its normal-approximation and
permutation p-values, and a percentile-bootstrap interval of a median. On scipy.stats: a block bootstrap for one
lineage's sampled generations, Spearman's rho and a median that skip undefined values, and Fisher's exact
test. None of them gives a verdict word: that is `tt_jax.study.decision`'s alone."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats as sps


def normal_quantile(p: float) -> float:
    """The standard normal quantile Phi^-1(p), 0 < p < 1, by bisection on math.erfc (to ~1e-12)."""
    if not 0 < p < 1:
        raise ValueError(f"p must be in (0, 1), got {p}")
    low, high = -40.0, 40.0
    for _ in range(200):
        mid = (low + high) / 2
        if 0.5 * math.erfc(-mid / math.sqrt(2)) < p:
            low = mid
        else:
            high = mid
    return (low + high) / 2


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """The Wilson score interval of a proportion successes / n:
        (p + z^2 / 2n -+ z sqrt(p (1 - p) / n + z^2 / 4n^2)) / (1 + z^2 / n),   z = Phi^-1(1 - (1 - confidence) / 2).
    (nan, nan) for n = 0."""
    if n == 0:
        return float("nan"), float("nan")
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, n], got {successes} of {n}")
    z = normal_quantile(1 - (1 - confidence) / 2)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def mann_whitney_u(x, y) -> float:
    """U of x against y: the number of pairs (x_i, y_j) with x_i > y_j, ties counting one half."""
    x, y = np.asarray(x, float)[:, None], np.asarray(y, float)[None, :]
    return float(np.sum(x > y) + 0.5 * np.sum(x == y))


def auc(positive_scores, negative_scores) -> float:
    """ROC AUC: the probability that a positive scores above a negative (ties one half), U / (n1 n0); nan if
    either group is empty."""
    n1, n0 = len(positive_scores), len(negative_scores)
    if n1 == 0 or n0 == 0:
        return float("nan")
    return mann_whitney_u(positive_scores, negative_scores) / (n1 * n0)


def ranks(values) -> np.ndarray:
    """Ranks 1..n of `values`, ties given their mean rank (midranks)."""
    v = np.asarray(values, float)
    order = np.argsort(v, kind="stable")
    r = np.empty(len(v))
    r[order] = np.arange(1, len(v) + 1)
    for value in np.unique(v):
        tied = v == value
        r[tied] = r[tied].mean()
    return r


def u_moments(x, y) -> tuple[float, float]:
    """Mean and tie-corrected variance of U (x against y) under the null:
        mu = n1 n0 / 2,  sigma^2 = n1 n0 / 12 ((n + 1) - sum_k (t_k^3 - t_k) / (n (n - 1)))."""
    n1, n0 = len(x), len(y)
    n = n1 + n0
    _, ties = np.unique(np.concatenate([np.asarray(x, float), np.asarray(y, float)]), return_counts=True)
    tie_term = float(np.sum(ties.astype(float) ** 3 - ties)) / (n * (n - 1)) if n > 1 else 0.0
    return n1 * n0 / 2, n1 * n0 / 12 * ((n + 1) - tie_term)


def mann_whitney_p(x, y, continuity: bool = True) -> float:
    """Two-sided p-value of U (x against y) by the normal approximation with the tie correction:
        mu = n1 n0 / 2,  sigma^2 = n1 n0 / 12 ((n + 1) - sum_k (t_k^3 - t_k) / (n (n - 1))),
        z = (|U - mu| - 1/2) / sigma (the 1/2 with `continuity`),  p = erfc(|z| / sqrt 2).
    nan if either group is empty, 1 if every value is tied."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) == 0 or len(y) == 0:
        return float("nan")
    mean, var = u_moments(x, y)
    if var <= 0:
        return 1.0
    deviation = abs(mann_whitney_u(x, y) - mean)
    if continuity:
        deviation = max(deviation - 0.5, 0.0)
    return float(math.erfc(deviation / math.sqrt(var) / math.sqrt(2)))


def auc_permutation_p(positive_scores, negative_scores, permutations: int = 2000, seed: int = 0) -> float:
    """Two-sided permutation p-value of the AUC against 1/2: the share of random relabellings (the observed one
    included, (k + 1) / (permutations + 1)) whose |AUC - 1/2| is at least the observed one."""
    pos, neg = np.asarray(positive_scores, float), np.asarray(negative_scores, float)
    n1, n0 = len(pos), len(neg)
    if n1 == 0 or n0 == 0:
        return float("nan")
    scores = np.concatenate([pos, neg])
    rank = ranks(scores)  # U from ranks (midranks for ties): U = R1 - n1 (n1 + 1) / 2
    rng = np.random.default_rng(seed)
    chosen = np.argsort(rng.random((permutations, len(scores))), axis=1)[:, :n1]
    u = rank[chosen].sum(axis=1) - n1 * (n1 + 1) / 2
    observed = abs(auc(pos, neg) - 0.5)
    extreme = np.abs(u / (n1 * n0) - 0.5) >= observed - 1e-12
    return float((extreme.sum() + 1) / (permutations + 1))


def bootstrap_median(values, confidence: float = 0.95, resamples: int = 2000, seed: int = 0):
    """(median, low, high): the sample median and its percentile-bootstrap interval. nan values are dropped
    ((nan, nan, nan) when none is left); inf stays, as a censored value larger than any other (a time to
    divergence that never came), so the median and its bounds may be inf."""
    v = np.asarray(values, float)
    v = v[~np.isnan(v)]
    if len(v) == 0:
        return float("nan"), float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    medians = np.median(v[rng.integers(0, len(v), (resamples, len(v)))], axis=1)
    alpha = (1 - confidence) / 2
    bound = lambda q: float(np.quantile(medians, q, method="inverted_cdf"))  # no interpolation: inf stays inf
    return float(np.median(v)), bound(alpha), bound(1 - alpha)


def block_bootstrap(rows, statistic, block: int = 10, resamples: int = 1000, seed: int = 0,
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
    alpha = (1 - confidence) / 2
    return [float(np.quantile(values, alpha)), float(np.quantile(values, 1 - alpha))]



def spearman_rho(x, y) -> float:
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = ~(np.isnan(x) | np.isnan(y))
    if keep.sum() < 3 or np.ptp(x[keep]) == 0 or np.ptp(y[keep]) == 0:
        return float("nan")
    return float(sps.spearmanr(x[keep], y[keep]).statistic)



def median_or_nan(values) -> float:
    v = np.asarray([x for x in values if x is not None], float)
    v = v[~np.isnan(v)]
    return float(np.median(v)) if len(v) else float("nan")



def fisher_exact(k1: int, n1: int, k0: int, n0: int) -> dict:
    """One-sided Fisher exact test that group 1's proportion k1/n1 exceeds group 0's k0/n0 (scipy)."""
    if n1 == 0 or n0 == 0:
        return dict(odds_ratio=float("nan"), p=float("nan"))
    result = sps.fisher_exact([[k1, n1 - k1], [k0, n0 - k0]], alternative="greater")
    return dict(odds_ratio=float(result.statistic), p=float(result.pvalue))
