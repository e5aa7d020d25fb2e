"""A registered sequential design (docs/studies.md, "Seeds until decided"): the study is decided at looks of
n_1 < n_2 < ... < n_K seeds an arm (the first n_k seeds each arm lists), and stops at the first look where
every row is decided, or at the last.

The family's alpha is split over the looks by an alpha-spending function f (Lan & DeMets 1983):
look k tests at alpha_k = f(t_k) - f(t_{k-1}), t_k = n_k / n_K the information fraction, f(1) = alpha. The
increments are used as a Bonferroni split (Holm within the family at alpha_k on look k's seeds), so that by the
union bound

    P(any true null rejected at any look) <= sum_k alpha_k = alpha

whatever the dependence between looks, whatever the test and its ties. This is more conservative than the
group-sequential boundaries of gsDesign or rpact, which use the joint normal distribution of the looks'
statistics; it is valid for exact rank and sign tests on a handful of seeds, where that normal theory is not.
`tests/test_sequential.py` simulates 10,000 studies under the null through the real decision code.

- "obrien-fleming": f(t) = 2 - 2 Phi(z_{1 - alpha/2} / sqrt(t)): little alpha early, most kept for the last look;
- "pocock": f(t) = alpha ln(1 + (e - 1) t): more alpha early, so an early stop is likelier, the last look dearer;
- "bonferroni": alpha / K at every look.

A row is *decided* once its word is reproduced, contradicted or no effect; that word is kept from the look that
gave it. Stopping for "no effect" only removes rejections, so it keeps the false "reproduced" within alpha; its
own error, "no effect" where the effect is at the band's edge, is bounded the same way only where a look reads
its interval at that look's level (`decision.NoEffect`, level "look"), and `tests/test_sequential.py` simulates it.
"""

from __future__ import annotations

import math

from scipy.special import ndtr, ndtri  # the normal cdf and its inverse (scipy.stats.norm's own)

from tt_jax.config import ConfigError
from tt_jax.study.words import DECIDED  # noqa: F401 (sequential.DECIDED, as callers read it)

SPENDING = ("obrien-fleming", "pocock", "bonferroni")


def spent(t: float, alpha: float, spending: str) -> float:
    """f(t): the alpha spent by information fraction t in [0, 1] (module docstring)."""
    if t <= 0:
        return 0.0
    if spending == "obrien-fleming":
        return float(2 - 2 * ndtr(ndtri(1 - alpha / 2) / math.sqrt(t)))
    if spending == "pocock":
        return float(alpha * math.log(1 + (math.e - 1) * t))
    if spending == "bonferroni":
        raise ValueError("bonferroni spends alpha / K a look, not by a function of t")
    raise ValueError(f"unknown spending {spending!r}")


def look_alphas(looks, alpha: float, spending: str) -> list[float]:
    """alpha_k of each look (seeds an arm, increasing): f(t_k) - f(t_{k-1}); they sum to alpha."""
    looks = list(looks)
    if spending == "bonferroni":
        return [alpha / len(looks)] * len(looks)
    t = [n / looks[-1] for n in looks]
    f = [spent(x, alpha, spending) for x in t]
    f[-1] = alpha  # f(1) = alpha exactly, not to the last bit of Phi
    return [f[0]] + [b - a for a, b in zip(f, f[1:])]


def single(seeds: int, alpha: float) -> dict:
    """The design of a plan with no `sequential`: one look at every seed, at the whole alpha."""
    return dict(looks=[seeds], spending=None, alphas=[alpha])


def design(plan: dict, seeds_per_arm: int, where) -> dict:
    """The plan's looks, checked: {looks, spending, alphas}. `seeds_per_arm`: the seeds every arm lists."""
    alpha = plan["rule"]["alpha"]
    spec = plan.get("sequential")
    if spec is None:
        return single(seeds_per_arm, alpha)
    if not isinstance(spec, dict) or "looks" not in spec:
        raise ConfigError(f"{where}: 'sequential' is {{\"looks\": [n_1, ..., n_K], \"spending\": ...}}")
    looks = spec["looks"]
    if (not isinstance(looks, list) or not looks
            or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 1 for n in looks)
            or looks != sorted(set(looks))):
        raise ConfigError(f"{where}: sequential.looks must be increasing whole numbers of seeds an arm, got {looks!r}")
    if looks[-1] != seeds_per_arm:
        raise ConfigError(f"{where}: the last look ({looks[-1]} seeds an arm) must be every seed an arm lists "
                          f"({seeds_per_arm}): the arms list the maximum")
    spending = spec.get("spending", "obrien-fleming")
    if spending not in SPENDING:
        raise ConfigError(f"{where}: sequential.spending is one of {', '.join(SPENDING)}, got {spending!r}")
    return dict(looks=looks, spending=spending, alphas=look_alphas(looks, alpha, spending))


def walk(looks: list[int], available: int, decide_at) -> list[dict]:
    """The looks the rule reaches: decide_at(k, n) gives look k's rows ({name: word}) on n seeds an arm; the walk
    stops after the first look where every row is decided (kept from an earlier look or decided now), after the
    last look, or before a look whose seeds are not all `available` yet (that look waits). Returns each reached
    look as {look, seeds, words, decided: {name: look it was decided at}}."""
    out, decided = [], {}
    for k, n in enumerate(looks, start=1):
        if n > available:
            break
        words = decide_at(k, n)
        decided = {**{name: k for name, w in words.items() if w in DECIDED and name not in decided}, **decided}
        out.append(dict(look=k, seeds=n, words=words, decided=dict(decided)))
        if len(decided) == len(words):
            break
    return out
