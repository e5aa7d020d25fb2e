"""The one decision rule of the confirmatory study (docs/preregistration.md, "The decision rule"): per-seed
effects in, a verdict word out that tells "the paper's direction" from "the opposite" from "no effect" from
"too few seeds".

- ties (an effect exactly at the null) are dropped from the sign test's n; undefined seeds (None or nan) from
  everything;
- the across-seed summary is the median of the defined effects (the fraction of seeds for "occurs" claims) with
  a percentile bootstrap interval over seeds;
- the test is the two-sided exact sign test across seeds, corrected by Holm within the claim's family;
- the words: reproduced / contradicted (corrected p < alpha, by the side most seeds are on), no effect (the
  interval inside the negligible band, with enough seeds), inconclusive (too few seeds), inconclusive.

"No effect" is an equivalence test: the interval inside (null - band, null + band) is the two one-sided tests of
"the effect is at least the band" (TOST), each at (1 - confidence) / 2. `NoEffect` says at which confidence. The
registered plans (no `no_effect_level`, or "fixed") read the 95 % interval at every look, band edges included.
At level "look" a look of alpha_k reads the interval at 1 - 2 min(alpha_k, alpha / 2), edges excluded: "no
effect" where the true effect is the band's edge then happens at look k with probability at most alpha_k / 2 ...
min(alpha_k, alpha / 2), and over the looks, by the union bound, at most alpha (the bound `tests/test_sequential.py`
checks by simulation), as "reproduced" under a true null. A single look reads the 95 % interval, as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

from tt_jax.study.stats import (bootstrap_interval, midrank_sum_p, moses_interval, sign_p,
                                two_sample_bootstrap)
from tt_jax.study.words import Word

ALPHA = 0.05
RESAMPLES = 10_000
UNDEFINED = Word.UNDEFINED  # kept by name: plans register it as a rule word
REGISTERED_CONFIDENCE = 0.95  # the registered plans' interval: "95 % percentile bootstrap", at every look
LEVELS = ("fixed", "look")
INTERVAL_METHODS = ("bootstrap", "moses")
WORDS = tuple(Word)


def defined(effects: dict) -> dict:
    """The seeds whose effect is a number."""
    return {s: float(e) for s, e in effects.items() if e is not None and not math.isnan(float(e))}


@dataclass(frozen=True)
class NoEffect:
    """How a rule reads "no effect" (module docstring): `level` "fixed" (the registered 95 % at every look, the
    band's edges inside it) or "look" (1 - 2 min(alpha_k, alpha / 2) at a look of alpha_k, the edges outside);
    `interval_method` of a comparison's shift: "bootstrap" (the percentile bootstrap) or "moses" (the exact
    distribution-free interval, `stats.moses_interval`); `alpha` the family's whole alpha."""
    level: str = "fixed"
    interval_method: str = "bootstrap"
    alpha: float = ALPHA

    def __post_init__(self):
        if self.level not in LEVELS:
            raise ValueError(f"no_effect_level is one of {', '.join(LEVELS)}, got {self.level!r}")
        if self.interval_method not in INTERVAL_METHODS:
            raise ValueError(f"interval_method is one of {', '.join(INTERVAL_METHODS)}, got {self.interval_method!r}")

    @classmethod
    def of(cls, rule: dict) -> "NoEffect":
        """A plan's `rule` read: the fields it lacks at the registered plans' values."""
        return cls(level=rule.get("no_effect_level", "fixed"),
                   interval_method=rule.get("comparison", {}).get("interval_method", "bootstrap"),
                   alpha=rule["alpha"])

    def confidence(self, look_alpha: float) -> float:
        """The interval's confidence at a look tested at `look_alpha`."""
        if self.level == "fixed":
            return REGISTERED_CONFIDENCE
        return 1 - 2 * min(look_alpha, self.alpha / 2)

    @property
    def edges_inside(self) -> bool:
        """Whether an interval ending exactly on null +- band lies inside the band (the registered plans' rule)."""
        return self.level == "fixed"


def inside_band(interval, null: float, band, *, edges: bool) -> bool:
    """Whether `interval` lies inside the band around `null`, its edges counting as inside where `edges`; never
    for an undefined interval or a row without a band."""
    low, high = interval
    if band is None or math.isnan(low) or math.isnan(high):
        return False
    if edges:
        return null - band <= low and high <= null + band
    return null - band < low and high < null + band


def sign_test(effects: dict, direction: int = 1, null: float = 0.0) -> dict:
    """k seeds on the paper's side of `null` (direction +1: above, -1: below) and `against` on the other; ties
    (exactly at the null) dropped from n = k + against; the two-sided exact binomial p (nan when n = 0)."""
    values = defined(effects)
    side = [np.sign((e - null) * direction) for e in values.values()]
    k, against = int(sum(x > 0 for x in side)), int(sum(x < 0 for x in side))
    n = k + against
    p = sign_p(k, n)
    return dict(k=k, against=against, ties=len(side) - n, n=n, defined=len(values),
                undefined=sorted(s for s in effects if s not in values), p=p)


def holm(pvalues: dict, m: int | None = None) -> dict:
    """Holm's step-down adjusted p-values: sorted p_(1) <= ... <= p_(k) of the rows that have one, adjusted
    p_(i) = max over j <= i of min(1, (m - j + 1) p_(j)). m is the family's registered size, by default every row
    given, nan p-values included: a row the data cannot test (its p nan) still counts in m, as if its p were 1
    (the plan corrects within the family it registered, not within the rows that happen to have a p). nan
    p-values stay nan."""
    tested = sorted(((p, name) for name, p in pvalues.items() if not math.isnan(p)))
    m = len(pvalues) if m is None else m
    if m < len(tested):
        raise ValueError(f"a family of {m} cannot hold {len(tested)} tested rows")
    out = {name: float("nan") for name in pvalues}
    running = 0.0
    for i, (p, name) in enumerate(tested):
        running = max(running, min(1.0, (m - i) * p))
        out[name] = running
    return out


def n_min(m: int, alpha: float = ALPHA) -> int:
    """The fewest seeds at which every one on the same side reaches corrected significance in a family of m:
    the smallest n with 2 * 0.5**n < alpha / m (the two-sided sign test's smallest p, Holm's strictest step)."""
    n = 1
    while 2 * 0.5 ** n >= alpha / max(m, 1):
        n += 1
    return n


def word(p_corrected: float, k: int, *, against: int, seeds_defined: int, interval, null: float, band, m: int,
         alpha: float = ALPHA, least: int | None = None, measured: int | None = None, edges: bool = True) -> str:
    """The verdict word of one row (module docstring); `band` None for claims with no negligible band. "Too few
    seeds" counts the seeds with a defined effect, ties included: many seeds exactly at the null are evidence of
    no effect, not a lack of seeds. Given `measured` (the seeds measured, defined or not; the plans that register
    the word), a row short of defined seeds although enough were measured is "inconclusive (undefined)": the
    measure, not the number of seeds, is what failed. `edges`: whether an interval ending on the band's edge is
    inside it (`NoEffect.edges_inside`)."""
    if not math.isnan(p_corrected) and p_corrected < alpha and k != against:
        return Word.REPRODUCED if k > against else Word.CONTRADICTED
    least = n_min(m, alpha) if least is None else least
    if seeds_defined < least:
        return Word.UNDEFINED if measured is not None and measured >= least else Word.TOO_FEW
    if inside_band(interval, null, band, edges=edges):
        return Word.NO_EFFECT
    return Word.INCONCLUSIVE


def summarise(effects: dict, direction: int = 1, *, null: float = 0.0, kind: str = "effect", seed: int = 0,
              resamples: int = RESAMPLES, confidence: float = REGISTERED_CONFIDENCE) -> dict:
    """One row's across-seed numbers before correction: the sign test and the summary with its interval at
    `confidence` (resamples 0: no interval, [nan, nan], as a simulation of the tests alone needs). For kind
    "occurs" the effects are 1 (occurs) or 0 (does not) and the null is 1/2."""
    test = sign_test(effects, direction, null)
    values = list(defined(effects).values())
    statistic = np.mean if kind == "occurs" else np.median
    summary = float(statistic(values)) if values else float("nan")
    return dict(**test, summary=summary, summary_of="fraction of seeds" if kind == "occurs" else "median",
                interval=bootstrap_interval(values, statistic, resamples=resamples, seed=seed, confidence=confidence)
                if resamples else [float("nan"), float("nan")])


def decide(rows: list[dict], alpha: float = ALPHA, undefined_word: bool = False, *, edges: bool = True) -> list[dict]:
    """Holm within each family, then each row's word. A row: {name, family, null, band, ...summarise(...)};
    rows with family None are "not tested". Every row of a family counts in its m, whether or not its p is
    defined: m is the family's registered size (the plan's "Families"), for Holm and for n_min alike. `edges` as
    for `word`. Returns the rows with m, n_min, p_corrected and verdict added."""
    families: dict = {}
    for r in rows:
        if r.get("family") is not None:
            families.setdefault(r["family"], []).append(r)
    out = []
    for r in rows:
        r = dict(r)
        family = families.get(r.get("family"))
        if family is None:
            out.append({**r, "m": 0, "n_min": None, "p_corrected": float("nan"), "verdict": Word.NOT_TESTED})
            continue
        m = len(family)
        adjusted = holm({x["name"]: x["p"] for x in family}, m)
        least = two_group_n_min(m, alpha) if r.get("test") == "two groups" else n_min(m, alpha)
        r.update(m=m, n_min=least, p_corrected=adjusted[r["name"]])
        r["verdict"] = word(r["p_corrected"], r["k"], against=r["against"], seeds_defined=r["defined"],
                            interval=r["interval"], null=r["null"], band=r.get("band"), m=m, alpha=alpha, least=least,
                            measured=r.get("measured") if undefined_word else None, edges=edges)
        out.append(r)
    return out


def decide_in_place_of(reading: dict, family_rows: list[dict], replaces: str, alpha: float = ALPHA,
                       **options) -> dict:
    """A sensitivity reading (e.g. another lambda threshold) decided as if it stood in `replaces`'s place in its
    family: Holm over the family's other rows' p and its own; `options` as for `decide`."""
    others = [x for x in family_rows if x["name"] != replaces]
    rows = decide([{**x} for x in others] + [{**reading, "name": replaces, "family": family_rows[0]["family"]}], alpha,
                  **options)
    return {**rows[-1], "name": reading["name"]}


# --- two groups of runs (population structures: runs of two structures are not paired) ----------------------

def two_group_n_min(m: int, alpha: float = ALPHA) -> int:
    """The smallest group size g at which two groups of g runs, completely separated, reach corrected
    significance in the two-sided exact Mann-Whitney test: 2 / C(2g, g) < alpha / m."""
    g = 1
    while 2 / math.comb(2 * g, g) >= alpha / max(m, 1):
        g += 1
    return g


def summarise_two_groups(group, reference, *, direction: int = 1, resamples: int = RESAMPLES, seed: int = 0) -> dict:
    """A row's numbers for `group` against `reference` (runs as the unit, unpaired): the difference of their
    medians with a percentile bootstrap interval (runs resampled within each group), the two-sided rank test of
    the two groups (`rank_test`: exact Mann-Whitney, or the exact permutation test of midranks with ties), and,
    for `word`, the side the difference is on (k = 1 on the paper's side, given by `direction` as for sign_test;
    against = 1 on the other) and the smaller group's size as the runs defined. Undefined (nan) runs are left
    out and counted (`undefined`: how many of each group)."""
    g, r = np.asarray(group, float), np.asarray(reference, float)
    dropped = dict(group=int(np.isnan(g).sum()), reference=int(np.isnan(r).sum()))
    g, r = g[~np.isnan(g)], r[~np.isnan(r)]
    if len(g) == 0 or len(r) == 0:
        return dict(k=0, against=0, ties=0, n=0, defined=0, undefined=dropped, p=float("nan"), summary=float("nan"),
                    summary_of="difference of medians", interval=[float("nan"), float("nan")], test="two groups",
                    method=None)
    difference = float(np.median(g) - np.median(r))
    return dict(k=int(difference * direction > 0), against=int(difference * direction < 0), ties=0, n=1,
                defined=int(min(len(g), len(r))), undefined=dropped, **rank_test(g, r),
                summary=difference, summary_of="difference of medians",
                interval=two_sample_bootstrap(g, r, statistic=np.median, resamples=resamples, seed=seed),
                test="two groups")


# --- two arms of a study: a per-seed measure compared between independent seed sets -------------------------

def hodges_lehmann(x, y) -> float:
    """The Hodges-Lehmann shift of x against y: the median of all differences x_i - y_j."""
    return float(np.median(np.subtract.outer(np.asarray(x, float), np.asarray(y, float))))


def rank_test(x, y) -> dict:
    """The two-sided exact rank test of two independent samples. Without ties: the exact Mann-Whitney test
    (scipy). With ties the exact null distribution of U is not the untied one, so the test is the exact
    permutation test of the midrank sum, over every relabelling of the pooled seeds (`stats.midrank_sum_p`)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    pooled = np.concatenate([x, y])
    if len(np.unique(pooled)) == len(pooled):
        return dict(p=float(sps.mannwhitneyu(x, y, alternative="two-sided", method="exact").pvalue),
                    method="exact Mann-Whitney")
    return dict(p=midrank_sum_p(x, y), method="exact permutation of midranks (ties)")


def summarise_shift(x: dict, y: dict, *, direction: int = 1, seed: int = 0, resamples: int = RESAMPLES,
                    interval_method: str = "bootstrap", confidence: float = REGISTERED_CONFIDENCE) -> dict:
    """A comparison row's numbers before correction, for the per-seed values `x` of arm X and `y` of arm Y
    ({seed: value}; None or nan undefined, left out): the Hodges-Lehmann shift X - Y with its interval at
    `confidence` (`interval_method` "bootstrap": percentile bootstrap, seeds resampled within each arm, none with
    resamples 0; "moses": the exact Moses interval), the two-sided rank test, and for `word` the side the shift
    is on (k = 1 on the registered `direction`'s side, against = 1 on the other, both 0 at no shift) and the
    smaller arm's number of defined seeds as the seeds defined. With an arm empty every number is undefined
    (nan), with an arm of one seed the interval."""
    gx, gy = defined(x), defined(y)
    vx, vy = np.asarray(list(gx.values()), float), np.asarray(list(gy.values()), float)
    base = dict(ties=0, n=1, defined=int(min(len(vx), len(vy))), defined_x=len(vx), defined_y=len(vy),
                undefined=sorted(s for s in list(x) + list(y) if s not in gx and s not in gy),
                summary_of="Hodges-Lehmann shift", test="two groups")
    if len(vx) == 0 or len(vy) == 0:
        return dict(base, k=0, against=0, n=0, p=float("nan"), method=None, summary=float("nan"),
                    interval=[float("nan"), float("nan")])
    shift = hodges_lehmann(vx, vy)
    interval = [float("nan"), float("nan")]  # one seed says nothing about the spread over seeds (as bootstrap_interval)
    if min(len(vx), len(vy)) >= 2 and interval_method == "moses":
        interval = moses_interval(vx, vy, confidence)
    elif min(len(vx), len(vy)) >= 2 and resamples:
        interval = two_sample_bootstrap(vx, vy, joint=hodges_lehmann, resamples=resamples, seed=seed,
                                        confidence=confidence)
    return dict(base, k=int(shift * direction > 0), against=int(shift * direction < 0), **rank_test(vx, vy),
                summary=shift, interval=interval)
