"""A study's wall time as its workflow spends it: the jobs `tt-jax study run` builds for each look (an evolve job
per group of an arm's seeds, then an export and a measure per seed, then the look's decision; the study's
decision at the end), each with its predicted seconds (start-up included: a job is a process that imports,
compiles and writes) and the cores it takes, run as Snakemake runs them on `cores` cores: a job starts once
those it needs are done and its cores are free. Model-free and light (no JAX): registration and the status
both read it."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Job:
    name: str
    seconds: float
    threads: int
    after: tuple[int, ...] = ()  # the indices (in the job list) of the jobs it needs


@dataclass(frozen=True)
class Times:
    """Predicted seconds of each job of a study (`job_times`), and the threads each takes
    (the workflow's resources: cpus_per_task)."""
    evolve_start: float  # an evolve job's start-up: the process, its imports, the first call's compilation
    seed_generation: float  # a seed-generation of the games, in a program of the study's group of seeds
    export: float
    measure: float
    look: float
    decide: float
    threads: dict  # {"evolve": 2, "export": 1, "measure": 2, "decide": 1}


def groups(seeds: list[int], looks: list[int], size: int) -> list[list[int]]:
    """An arm's seeds in evolve jobs: groups of at most `size`, none across a look's boundary (as the workflow)."""
    out = []
    for start, end in zip([0, *looks[:-1]], looks):
        out += [seeds[i:min(i + size, end)] for i in range(start, end, size)]
    return out


def jobs(arms: list[list[int]], looks: list[int], *, upto: int, generations: int, group_size: int,
         times: Times) -> list[Job]:
    """The jobs of looks 1..`upto` and the study's decision: `arms` are each arm's seeds in their order."""
    out: list[Job] = []
    decided = None  # the previous look's decision: the next look's jobs are built once it is known
    for k in range(upto):
        start, end = ([0, *looks][k], looks[k])
        measured = []
        for seeds in arms:
            for group in groups(seeds[start:end], [end - start], group_size):
                evolve = len(out)
                out.append(Job("evolve", times.evolve_start + generations * len(group) * times.seed_generation,
                               times.threads["evolve"], () if decided is None else (decided,)))
                for _ in group:
                    out.append(Job("export", times.export, times.threads["export"], (evolve,)))
                    out.append(Job("measure", times.measure, times.threads["measure"], (len(out) - 1,)))
                    measured.append(len(out) - 1)
        out.append(Job("look", times.look, times.threads["decide"], tuple(measured)))
        decided = len(out) - 1
    out.append(Job("decide", times.decide, times.threads["decide"], (decided,)))
    return out


def wall(jobs: list[Job], cores: int) -> float:
    """Seconds until the last job ends: each job, in list order, starts at the first moment its needs are done
    and min(threads, cores) cores stay free for its whole length (Snakemake's local scheduler, in the order it
    builds the jobs)."""
    done: dict[int, float] = {}
    placed: list[tuple[float, float, int]] = []  # (start, end, cores)
    used = lambda at: sum(c for s, e, c in placed if s <= at < e)
    for i, job in enumerate(jobs):
        need, ready = min(job.threads, cores), max((done[j] for j in job.after), default=0.0)
        for t in sorted({ready, *(e for _, e, _ in placed if e > ready)}):
            inside = [t, *(s for s, _, _ in placed if t < s < t + job.seconds)]
            if all(used(at) + need <= cores for at in inside):
                break
        placed.append((t, t + job.seconds, need))
        done[i] = t + job.seconds
    return max(done.values(), default=0.0)


def left(arms: list[list[dict]], *, generations: int, group_size: int, times: Times, cores: int, last: bool) -> float:
    """Seconds left until a look is decided, from where its seeds stand: `arms` are each arm's rows of that
    look's seeds (seed, generations reached, exported, measured, as `tt_jax.study.progress` reads them). A seed
    not exported is still to evolve its remaining generations, if any (in groups of `group_size`, each group's job
    with its start-up), then to export; a seed not measured to measure; then the look's decision, and the
    study's where the look is the `last`."""
    out: list[Job] = []
    measured = []
    for rows in arms:
        exported = {}  # seed: the index of its export job
        evolving = [r for r in rows if not r["exported"] and r["generations"] < generations]
        for r in rows:  # evolved to the end, not yet exported
            if not r["exported"] and r["generations"] >= generations:
                out.append(Job("export", times.export, times.threads["export"]))
                exported[r["seed"]] = len(out) - 1
        for i in range(0, len(evolving), group_size):
            group = evolving[i:i + group_size]
            remaining = sum(max(0, generations - r["generations"]) for r in group)
            out.append(Job("evolve", times.evolve_start + times.seed_generation * remaining, times.threads["evolve"]))
            evolve = len(out) - 1
            for r in group:
                out.append(Job("export", times.export, times.threads["export"], (evolve,)))
                exported[r["seed"]] = len(out) - 1
        for r in rows:
            if not r["measured"]:
                after = (exported[r["seed"]],) if r["seed"] in exported else ()
                out.append(Job("measure", times.measure, times.threads["measure"], after))
                measured.append(len(out) - 1)
    out.append(Job("look", times.look, times.threads["decide"], tuple(measured)))
    if last:
        out.append(Job("decide", times.decide, times.threads["decide"], (len(out) - 1,)))
    return wall(out, cores)


# --- the times: the model's (its plug's light part, `timing`) and the jobs' start-ups ------------------------

def timing(study):
    """The light timing part of the study's model (`<its package>.study.timing`), found without importing the
    model: needs(plan), MEASURE_ITEMS, generation(group_size); None where the model has none."""
    from tt_jax import tasks
    from tt_jax.config import ConfigError
    from tt_jax.study import design

    try:
        return tasks.study_plug(design.task_of({a.name: a.config for a in study.arms}, study.folder), "timing")
    except ConfigError:
        return None  # a model without one: its studies' times are not measured


def seed_times(plan: dict, study) -> dict:
    """A study's seed's predicted seconds: evolving (the games of a generation of a seed in a program of the study's
    group of seeds, as the model's evolve benchmark timed them for the nearest group size timed, and its first
    call's compilation shared by the group) and measuring for what the plan's rows need (the durations.json item
    of the model's `MEASURE_ITEMS`). The archive's share is left out: 23 minutes for 10,000 generations of 4 seeds
    (the noise study's jobs) is the games' time alone, to a few per cent."""
    return _model_times(plan, study)[0]


def _model_times(plan: dict, study) -> tuple[dict, dict | None]:
    """`seed_times`, and the model's timed generation it rests on (its `generation(group_size)`; None where the
    model's timing is missing or untimed)."""
    from tt_jax import durations

    model = timing(study)
    if model is None or not all(hasattr(model, n) for n in ("needs", "MEASURE_ITEMS", "generation")):
        return dict(evolve=None, measure=None, total=None, needs=None, group=study.group_size, timed_as=None), None
    timed = model.generation(study.group_size)
    games, first = (None, None) if timed is None else (timed["seed_generation"], timed["first_call"])
    evolve = None if None in (games, first) else study.generations * games + first / timed["timed_as"]
    level = model.needs(plan)
    measure = durations.seconds(model.MEASURE_ITEMS[level])
    total = None if None in (evolve, measure) else evolve + measure
    return dict(evolve=evolve, measure=measure, total=total, needs=level, group=study.group_size,
                timed_as=None if timed is None else timed["timed_as"]), timed


def job_times(plan: dict, study) -> Times | None:
    """Each job of a study's workflow, predicted: an evolve job's start-up (a one-generation run, `job_evolve`) and
    the games of its seeds (as `seed_times`), a seed's export (`export`) and measure (for what the rows need), a
    look's decision (`job_look`) and the study's (`job_decide`); None where one of them is not measured."""
    import tt_jax.workflow
    from tt_jax import durations

    seed, timed = _model_times(plan, study)
    found = dict(evolve_start=durations.seconds("job_evolve"),
                 seed_generation=None if timed is None else timed["seed_generation"],
                 export=durations.seconds("export"), measure=seed["measure"], look=durations.seconds("job_look"),
                 decide=durations.seconds("job_decide"))
    if None in found.values():
        return None
    return Times(**found, threads=tt_jax.workflow.threads(study.folder))
