"""What a seed of a turn-taking study must be measured for, and how long one seed takes to evolve and measure:
the light part of registration's table that `study.py --status` needs too, so that the status reads files
without importing JAX or scipy.stats."""

from __future__ import annotations

from tt_jax.cli import durations
from tt_jax.study import design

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


def per_seed(plan: dict, study: design.Study) -> dict:
    """A seed's predicted seconds: evolving (the games of a generation of the study's group of seeds in one
    program, as generation_<S>seeds.json timed them for the nearest group size S that was timed, and its first
    call's compilation shared by the group) and measuring for what the plan's rows need (durations.json's study
    items). The archive's share is left out: 23 minutes for 10,000 generations of 4 seeds (the noise study's
    jobs) is the games' time alone, to a few per cent."""
    timed = durations.timed_group(study.group_size)
    games, first = (None, None) if timed is None else (durations.seed_generation(timed), durations.first_call(timed))
    evolve = None if None in (games, first) else study.generations * games + first / timed
    level = needs(plan)
    measure = durations.seconds({"history": "study_history", "dense": "study_dense", "all": "study"}[level])
    total = None if None in (evolve, measure) else evolve + measure
    return dict(evolve=evolve, measure=measure, total=total, needs=level, group=study.group_size, timed_as=timed)
