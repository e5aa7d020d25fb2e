"""A new study's plan at its documented defaults (docs/studies.md, "plan.json, field by field"), for a given number
of generations: what `tt-jax new-study` writes beside the study.yaml it writes.

Two regimes. From 1,000 generations on, the confirmatory plan's own values (the noise study's at 3,000): a dense
sample every 10th generation, a base sample every 100th, replays of 1,000 steps. Below that (a short study, a test
of the machinery) every sample scales with the run, and the replays shorten to 200 steps so a seed measures in
seconds. The plan holds no arms, seeds or generations: it takes them from study.yaml, and its hash covers both.
"""

from __future__ import annotations

from tt_jax.study import template as common_template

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
    return common_template.rule(
        resamples=10000 if generations >= LONG else 1000, min_pairs=5 if generations >= LONG else 1,
        paper_claims="a paper claim is decided on its arm's seeds exactly as in the confirmatory study: the "
                     "registered catalog's kind, direction, null and band, the sign test, at the primary label "
                     "threshold")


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
