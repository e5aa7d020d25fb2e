"""What a seed of a turn-taking study must be measured for: the light part of registration's table that
`study.py --status` needs too (with `tt_jax.cli.durations.study_seed`, a seed's time), so that the status reads
files without importing JAX or scipy.stats."""

from __future__ import annotations

# measures read from metrics.jsonl alone: a seed measured for them replays no game
HISTORY_MEASURES = ("established_generation", "turn_taking_fraction", "final_best_fitness")
HISTORY_CLAIMS = ("turn_taking_evolves", "turn_taking_established_late")
DENSE_MEASURES = ("regular_fraction",)
DENSE_CLAIMS = ("regular_before_chaotic",)


def needs(plan: dict) -> str:
    """What a seed must be measured for, for the plan's rows: "history" (metrics.jsonl only), "dense" (and the
    dense replays' labels) or "all" (the confirmatory measurement)."""
    level = "history"
    for r in plan["claims"]:
        name = r.get("measure") if r["kind"] == "comparison" else r.get("claim")
        if name in HISTORY_MEASURES or name in HISTORY_CLAIMS:
            continue
        if name in DENSE_MEASURES or name in DENSE_CLAIMS:
            level = "dense"
            continue
        return "all"
    return level
