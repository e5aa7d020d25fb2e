"""A new study's plan at its documented defaults (docs/studies.md, "plan.json, field by field"), for a given number
of generations: what `tt-jax new-study` writes beside the study.yaml it writes.

Two regimes. From 1,000 generations on, the confirmatory plan's own values (the noise study's at 3,000): a dense
sample every 10th generation, a base sample every 100th, replays of 1,000 steps. Below that (a short study, a test
of the machinery) every sample scales with the run, and the replays shorten to 200 steps so a seed measures in
seconds. The plan holds no arms, seeds or generations: it takes them from study.yaml, and its hash covers both.
"""

from __future__ import annotations

from tt_jax.study.words import Word

LONG = 1000  # generations from which a study is measured as the confirmatory study is
# what new_study.py writes as a comparison's hypothesis, for its author to replace; register.py refuses it
HYPOTHESIS_PLACEHOLDER = "(why X should lie on this side of Y: fill in)"


def sampling(generations: int) -> dict:
    g = generations
    if g >= LONG:
        return dict(base_step=100, dense_step=10, steps=1000, transient=200, finite_time=[340, 1000],
                    window=500, half=g // 2)
    dense = max(1, g // 12)
    base = 2 * dense
    return dict(base_step=base, dense_step=dense, steps=200, transient=50, finite_time=[50, 200],
                window=max(base, g // 3), half=g // 2)


LABELS = dict(thresholds=[0.005, 0.01, 0.02], primary_threshold=0.01, min_switches=6, max_share=0.7,
              rounding_epsilon=1e-06, rounding_directions=[[1, 0], [-1, 0], [0, 1], [0, -1]],
              majority="the label most of the original replay and the four rounding-level replays give (ties: the "
                       "original's)")


def measures(generations: int) -> dict:
    g = generations
    if g >= LONG:
        return dict(noise_levels=[0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3], noise_repeats=8,
                    perturbation_strength=1.0, perturbation_times=[340, 200, 500], perturbation_repeats=4,
                    switch_window=10, permutations=200, evolution_noise_repeats=2, established_window=50,
                    established_reference=min(2000, 2 * g // 3), evolves_last=min(2000, 2 * g // 3))
    return dict(noise_levels=[0.0, 0.02, 0.1], noise_repeats=2, perturbation_strength=1.0, perturbation_times=[50],
                perturbation_repeats=1, switch_window=10, permutations=10, evolution_noise_repeats=2,
                established_window=max(2, g // 12), established_reference=max(1, 2 * g // 3),
                evolves_last=max(1, g // 3))


def rule(generations: int) -> dict:
    return {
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
        "bootstrap_resamples": 10000 if generations >= LONG else 1000,
        "bootstrap_seed": 0,
        "min_pairs": 5 if generations >= LONG else 1,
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
        "paper_claims": "a paper claim is decided on its arm's seeds exactly as in the confirmatory study: the "
        "registered catalog's kind, direction, null and band, the sign test, at the primary label "
        "threshold",
    }


def plan(title: str, generations: int, families: dict, claims: list[dict], sequential: dict | None = None,
         document: str = "") -> dict:
    """A complete plan.json for `generations`, every field but the rows at its default."""
    out = dict(title=title, version=1, registered="the date of the commit that adds plan.sha256",
               document=document, sampling=sampling(generations), labels=dict(LABELS),
               measures=measures(generations), rule=rule(generations), families=families, claims=claims)
    if sequential is not None:
        out["sequential"] = sequential
    return out


def export_options(generations: int) -> str:
    """tt-jax export's options that keep every generation the plan samples."""
    s = sampling(generations)
    return f"--best-every {s['dense_step']} --elites-every {s['base_step']}"
