"""How long a seed of a perceptual-crossing study takes, without importing JAX (`tt_jax.study.schedule`): what it
must be measured for, the durations item that timed that measure, and its generations' time."""

from __future__ import annotations

from tt_jax import durations

# per-seed measures read from metrics.jsonl alone: a seed measured for them plays no trial
HISTORY = ("final_best_fitness", "crossing_generation")

# the durations.json items: a history-only measure is a start-up and a file read, as the turn-taking model's
# (`tt-jax study ... --measure-only` on a history plan); the ghost measure is timed by the ghost study of the
# 8 committed PCE exports (one best pair each at 4 shifts, start-up included), an upper bound for one seed's
# best pair at 2 shifts
MEASURE_ITEMS = {"history": "study_history", "ghost": "ghost"}


def needs(plan: dict) -> str:
    """"history" where every row reads metrics.jsonl alone, else "ghost" (the best pair's ghost trials)."""
    names = [r["measure"] if r["kind"] == "comparison" else r["claim"] for r in plan["claims"]]
    return "history" if all(n in HISTORY for n in names) else "ghost"


def generation(group_size: int) -> dict | None:
    """A seed's generation in a program of `group_size` seeds, as benchmarks/pce_evolution.py timed it for the
    nearest number of seeds timed (pce_evolution.json: one; pce_evolution_<S>seeds.json: S; the smaller on a
    tie), the published CS2 settings: {seed_generation, first_call, timed_as}; None where none was timed."""
    nearest = durations.nearest_timed(r"pce_evolution(?:_(\d+)seeds)?\.json", group_size)
    if nearest is None:
        return None
    found = durations.load(nearest[1])
    return dict(seed_generation=found["median_s_per_generation"] / found["seeds"],
                first_call=found["first_generation_s"], timed_as=found["seeds"])
