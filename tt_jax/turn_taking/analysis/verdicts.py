"""The seed as the unit of evidence (issue 19): every claim of the paper's section 4 as one effect per seed, a
lineage-aware interval within the seed, "k of n seeds in the paper's direction" and a test across seeds, and
the verdict word by one stated rule (`RULE`).

Successive sampled best pairs of one run are one lineage, not independent samples: the within-seed interval is
a bootstrap over blocks of `BLOCK` consecutive sampled generations, and the primary test counts seeds. Pair-level
pooled tests (`tt_jax.turn_taking.analysis.evidence.pool`) stay beside it as secondary numbers. Comparisons of regular with
chaotic pairs hold the generation fixed (a per-seed least-squares fit of the outcome on generation and label),
since the labels' generations differ (regular pairs are early, chaotic ones late).

Every statistic here takes one seed's rows (evidence.measure_seed's, with the labels' majority over
rounding-level replays, `evidence.measure_supplement`) and returns a number, or nan where the seed lacks what it
needs (e.g. no regular pair).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats as sps

BLOCK = 10  # sampled generations per bootstrap block: 1,000 generations of a run sampled every 100
MIN_SEEDS = 6  # "reproduced" needs the paper's direction on at least this many of 8 seeds (scaled: 3/4 of them)
ALPHA = 0.05
MIN_DEFINED = 3  # fewer seeds with a defined effect: "not tested"
RULE = (
    "*reproduced*: the effect is in the paper's direction on at least 6 of the 8 seeds (three quarters of the runs) "
    "and the seed-level test (one-sided exact binomial test of k seeds in the paper's direction among the n seeds "
    "where the effect is defined, against 1/2) gives p < 0.05; *partly*: in the paper's direction on more than half "
    "of the n seeds without meeting that rule; *not reproduced*: on half of them or fewer; *not tested*: defined on "
    "fewer than 3 seeds, or not measured. A claim that something occurs (not a difference) is *reproduced* when it "
    "occurs on at least 6 of 8 seeds, *partly* on 2-5, *not reproduced* on 0-1.")


# --- within one seed --------------------------------------------------------------------------------------

def block_bootstrap(rows, statistic, block: int = BLOCK, resamples: int = 1000, seed: int = 0,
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


def label_effect(rows, outcome, label_key: str = "label_majority", scale: float = 1000.0) -> float:
    """The difference chaotic - regular in `outcome(row)` among the seed's turn-taking pairs with the generation
    held fixed: the label's coefficient in the least-squares fit outcome ~ 1 + generation / scale + chaotic.
    nan without at least one pair of each label and four pairs in all, or where an outcome is nan."""
    tt = [r for r in rows if r[label_key] in ("regular", "chaotic")]
    y = np.asarray([outcome(r) for r in tt], float)
    keep = ~np.isnan(y)
    tt, y = [r for r, k in zip(tt, keep) if k], y[keep]
    chaotic = np.asarray([r[label_key] == "chaotic" for r in tt], float)
    if len(tt) < 4 or chaotic.sum() == 0 or chaotic.sum() == len(tt):
        return float("nan")
    X = np.column_stack([np.ones(len(tt)), [r["generation"] / scale for r in tt], chaotic])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    return float(coef[2])


def order_auc(rows, label_key: str = "label_majority") -> float:
    """P(a chaotic pair's generation > a regular pair's) - 1/2 (ties one half): > 0 when regular pairs come first."""
    reg = [r["generation"] for r in rows if r[label_key] == "regular"]
    cha = [r["generation"] for r in rows if r[label_key] == "chaotic"]
    if not reg or not cha:
        return float("nan")
    u = sps.mannwhitneyu(cha, reg, alternative="greater", method="asymptotic").statistic
    return float(u / (len(reg) * len(cha)) - 0.5)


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


# --- across seeds -------------------------------------------------------------------------------------------

def across_seeds(effects: dict, direction: int = 1, null: float = 0.0) -> dict:
    """k of the n seeds with a defined effect lie on the paper's side of `null` (direction +1: above, -1: below;
    an effect exactly at the null counts against), and the one-sided exact binomial test of k in n against 1/2."""
    defined = {s: e for s, e in effects.items() if e is not None and not math.isnan(e)}
    k = sum((e - null) * direction > 0 for e in defined.values())
    n = len(defined)
    p = float(sps.binomtest(k, n, 0.5, alternative="greater").pvalue) if n else float("nan")
    return dict(k=int(k), n=n, seeds=len(effects), sign_test_p=p)


def verdict(k: int, n: int, seeds: int, p: float, kind: str = "effect") -> str:
    """The verdict word by RULE. kind "effect": a difference in the paper's direction; "occurs": a phenomenon
    that occurs on a seed or not (k = the seeds where it occurs, of `seeds`)."""
    need = math.ceil(MIN_SEEDS / 8 * seeds)
    if kind == "occurs":
        return "reproduced" if k >= need else ("partly" if k >= 2 else "not reproduced")
    if n < MIN_DEFINED:
        return "not tested"
    if k >= need and p < ALPHA:
        return "reproduced"
    return "partly" if k > n / 2 else "not reproduced"


def claim(name: str, section: str, paper: str, measure: str, seeds: dict, statistic, direction: int = 1,
          null: float = 0.0, kind: str = "effect", bootstrap: bool = True, seed: int = 0, **extra) -> dict:
    """One row of the claims table: each seed's effect (statistic of its rows) with its block-bootstrap interval,
    k of n in the paper's direction, the sign test and the verdict. `seeds`: {seed: rows}."""
    per_seed = {}
    for s, rows in sorted(seeds.items()):
        effect = statistic(rows)
        per_seed[s] = dict(effect=effect, ci95=(block_bootstrap(rows, statistic, seed=seed + int(s))
                                                if bootstrap and not math.isnan(effect) else None))
    test = across_seeds({s: v["effect"] for s, v in per_seed.items()}, direction, null)
    word = verdict(test["k"], test["n"], test["seeds"], test["sign_test_p"], kind)
    return dict(name=name, section=section, paper=paper, measure=measure, direction=direction, null=null,
                kind=kind, per_seed=per_seed, **test, verdict=word, **extra)


def not_tested(name: str, section: str, paper: str, why: str) -> dict:
    return dict(name=name, section=section, paper=paper, measure=why, per_seed={}, k=0, n=0, seeds=0,
                sign_test_p=float("nan"), verdict="not tested")


def fisher_exact(k1: int, n1: int, k0: int, n0: int) -> dict:
    """One-sided Fisher exact test that group 1's proportion k1/n1 exceeds group 0's k0/n0 (scipy)."""
    if n1 == 0 or n0 == 0:
        return dict(odds_ratio=float("nan"), p=float("nan"))
    result = sps.fisher_exact([[k1, n1 - k1], [k0, n0 - k0]], alternative="greater")
    return dict(odds_ratio=float(result.statistic), p=float(result.pvalue))


def run_level_mann_whitney(lower, higher) -> dict:
    """Runs as the unit (e.g. 8 runs of one population structure against 8 of another): is `lower` below
    `higher`? scipy's exact one-sided Mann-Whitney U; k = runs of `lower` below the median of `higher`."""
    lower, higher = np.asarray(lower, float), np.asarray(higher, float)
    if len(lower) == 0 or len(higher) == 0:
        return dict(n_lower=len(lower), n_higher=len(higher), p=float("nan"), k=0)
    result = sps.mannwhitneyu(lower, higher, alternative="less", method="auto")
    return dict(n_lower=len(lower), n_higher=len(higher), u=float(result.statistic), p=float(result.pvalue),
                k=int(np.sum(lower < np.median(higher))), auc=float(result.statistic / (len(lower) * len(higher))))
