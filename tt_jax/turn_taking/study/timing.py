"""How long a seed of a turn-taking study takes: what it must be measured for, the durations item that timed
that measure, and its generations' time. The light part of the study plug (`tt_jax.tasks.study_plug(name,
"timing")`) that registration's time and `tt-jax study --status` read (`tt_jax.study.schedule.seed_times`),
so that the status reads files without importing JAX or scipy.stats."""

from __future__ import annotations

from tt_jax import durations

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


# the durations.json item that timed a seed's measure at each level (`tt-jax study ... --measure-only`)
MEASURE_ITEMS = {"history": "study_history", "dense": "study_dense", "all": "study"}


def generation(group_size: int) -> dict | None:
    """A generation's games of one seed in a program of `group_size` seeds, as generation_<S>seeds.json timed them
    for the nearest group size S that was timed, and the first call's compilation: {seed_generation, first_call,
    timed_as}; None where none was timed."""
    timed = durations.timed_group(group_size)
    if timed is None:
        return None
    return dict(seed_generation=durations.seed_generation(timed), first_call=durations.first_call(timed),
                timed_as=timed)
