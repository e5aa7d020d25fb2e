"""Exploratory readings of a decided study's comparison rows (docs/studies.md, "Beyond the verdict"): what the
registered Hodges-Lehmann shift does not say about the same per-seed values. None of them is a verdict: no
alpha is spent on them, and the page that quotes one says so.

For a comparison of arm X against arm Y, on the seeds the decision reached:
- **undefined seeds**: how many of each arm, and the two-sided Fisher exact p of the two counts (a measure that
  fails more often in one arm is itself a difference the shift leaves out);
- **the difference of means** X - Y of the defined values, with a percentile bootstrap interval (seeds resampled
  within each arm): a location shift says nothing of a tail;
- **above a threshold**: how many defined seeds of each arm lie above `above` (e.g. 0.8 regular), with the
  Fisher exact p;
- **undefined counted as a value** (`undefined_as`, e.g. 0 for a fraction of turn-takers where no pair takes
  turns): the shift, its exact Moses interval and the exact rank test with those seeds put back.
"""

from __future__ import annotations

import numpy as np

from tt_jax.study import decision
from tt_jax.study.stats import fisher_exact, moses_interval, two_sample_bootstrap


def comparison(per_arm: dict, arms: list[str], *, above: float | None = None, undefined_as: float | None = None,
               confidence: float = 0.95, resamples: int = 10_000, seed: int = 0) -> dict:
    """The readings of one comparison row (module docstring): `per_arm` {arm: {seed: value or None}}, `arms`
    [X, Y]. A reading an arm cannot give (no defined seed) is None."""
    x_arm, y_arm = arms
    values = {a: [v for v in per_arm[a].values() if v is not None] for a in arms}
    undefined = {a: len(per_arm[a]) - len(values[a]) for a in arms}
    out = dict(arms=list(arms), seeds={a: len(per_arm[a]) for a in arms}, undefined=undefined,
               undefined_p=fisher_p(undefined[x_arm], len(per_arm[x_arm]), undefined[y_arm], len(per_arm[y_arm])),
               confidence=confidence)
    x, y = (np.asarray(values[a], float) for a in arms)
    out["difference_of_means"] = None
    if len(x) and len(y):
        out["difference_of_means"] = dict(mean_x=float(x.mean()), mean_y=float(y.mean()),
                                          difference=float(x.mean() - y.mean()),
                                          interval=two_sample_bootstrap(x, y, statistic=np.mean, resamples=resamples,
                                                                        seed=seed, confidence=confidence),
                                          resamples=resamples)
    if above is not None:
        k = {a: int(np.sum(np.asarray(values[a], float) > above)) for a in arms}
        out["above"] = dict(threshold=above, seeds=k, defined={a: len(values[a]) for a in arms},
                            p=fisher_p(k[x_arm], len(values[x_arm]), k[y_arm], len(values[y_arm])))
    if undefined_as is not None:
        filled = {a: np.asarray([undefined_as if v is None else v for v in per_arm[a].values()], float) for a in arms}
        fx, fy = filled[x_arm], filled[y_arm]
        out["undefined_counted"] = None if not len(fx) or not len(fy) else dict(
            value=undefined_as, shift=decision.hodges_lehmann(fx, fy), interval=moses_interval(fx, fy, confidence),
            interval_method="moses", **decision.rank_test(fx, fy))
    return out


def fisher_p(k1: int, n1: int, k0: int, n0: int) -> float | None:
    """The two-sided Fisher exact p of k1 of n1 against k0 of n0 (`stats.fisher_exact`); None for an empty
    group."""
    if n1 == 0 or n0 == 0:
        return None
    return fisher_exact(k1, n1, k0=k0, n0=n0, alternative="two-sided")["p"]


def study(result: dict, *, above: float | None = None, undefined_as: float | None = None, **options) -> dict:
    """Every comparison row of a decided study's results.json read (`comparison`), at the seeds its decision
    reached; {"rows": []} where it has none."""
    rows = [dict(name=r["name"], measure=r["measure"], look_seeds=r.get("look_seeds"), verdict=r["verdict"],
                 **comparison(r["per_arm"], r["arms"], above=above, undefined_as=undefined_as, **options))
            for r in result["claims"] if r["kind"] == "comparison"]
    return dict(study=result["study"], plan_sha256=result["plan_sha256"], status=result["status"],
                exploratory="readings beside the registered verdict, no alpha spent on them", rows=rows)
