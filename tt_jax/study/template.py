"""What every new plan starts from, for any model: the one decision rule at its documented defaults, which a
model's plan template (its plug's `plan_template`) completes with its own sampling and measures."""

from __future__ import annotations

from tt_jax.study.words import Word


def rule(*, resamples: int, paper_claims: str, min_pairs: int | None = None) -> dict:
    """The decision rule every new plan starts from (docs/studies.md, "plan.json, field by field"): `resamples` of
    the bootstrap, the model's words for how a paper claim is decided, and, for a model whose seeds rest on pairs
    (turn-taking), the fewest pairs a seed's effect needs (`min_pairs`)."""
    out = {
        "alpha": 0.05,
        "unit": "seed",
        "test": "two-sided exact sign test (scipy.stats.binomtest, p = 1/2) of the seeds on the paper's side of the "
        "null against those on the other side",
        "ties": "a seed whose effect equals the null exactly is dropped from the test's n (and counted as a tie)",
        "undefined": "a seed where the effect is undefined (see each claim's 'defined') is left out of n and of the "
        "interval",
        "correction": "holm",
        "summary": ("median of the defined per-seed effects (for 'occurs' claims: the fraction of seeds where it "
                    "occurs)"),
        "interval": "percentile bootstrap over the defined seeds, at confidence 1 - 2 min(alpha_k, alpha / 2) at a "
        "look of alpha_k (95 % at a single look)",
        "no_effect_level": "look",
        "bootstrap_resamples": resamples,
        "bootstrap_seed": 0,
        "min_pairs": min_pairs,
        "words": {
            Word.REPRODUCED: "Holm-corrected p < alpha and more seeds on the paper's side than on the other",
            Word.CONTRADICTED: "Holm-corrected p < alpha and more seeds on the other side",
            Word.NO_EFFECT: "not the above, at least n_min seeds defined, and the interval lies strictly inside "
            "(null - band, null + band): two one-sided tests at the look's level",
            "inconclusive (undefined)": "not the above and fewer than n_min seeds defined although at least n_min "
            "were measured: the measure is undefined on too many seeds, which more "
            "generations or another measure may mend and more seeds may not",
            Word.TOO_FEW: "not the above and fewer than n_min seeds measured: even every seed on "
            "one side could not reach corrected significance",
            Word.INCONCLUSIVE: "anything else: the seeds point both ways and the interval is wider than the band",
        },
        "n_min": "the smallest n with 2 * 0.5**n < alpha / m, m the number of claims in the family (at a look, "
        "alpha is the look's)",
        "comparison": {
            "unit": "seed; the seeds of two arms are independent samples",
            "test": "two-sided exact Mann-Whitney test (scipy.stats.mannwhitneyu, method='exact') of arm X's per-seed "
            "values against arm Y's",
            "ties": "where any two pooled values are equal, the exact permutation test of the midrank sum over every "
            "relabelling of the pooled seeds (its exact distribution, tt_jax.study.stats.midrank_sum_p; two-sided: "
            "twice the smaller tail) instead",
            "undefined": "a seed whose value is undefined is left out of its arm",
            "summary": "the Hodges-Lehmann shift X - Y (the median of all differences x_i - y_j)",
            "interval": "the exact Moses interval of the shift (the order statistics of the differences x_i - y_j "
            "that the untied Mann-Whitney null distribution gives), at confidence 1 - 2 min(alpha_k, alpha / 2)",
            "interval_method": "moses",
            "words": "as for a paper claim, with the registered direction's side for 'the paper's side', the null 0 "
            "and the row's band; seeds: the smaller arm's",
            "n_min": "the smallest g with 2 / C(2g, g) < alpha / m (two completely separated arms of g seeds reach "
            "corrected significance)",
        },
        "paper_claims": paper_claims,
    }
    if min_pairs is None:
        del out["min_pairs"]
    return out
