"""Where a running study stands (`tt-jax study studies/NAME --status`): per arm, the seeds whose runs exist
and the generations they have reached, the seeds exported and measured; the looks decided and what they said;
and the time left until the next look is decided, job by job at the measured rates and start-ups
(`tt_jax.study.schedule.left`). Read from the files
alone, so it can be asked at any time, from another terminal, while the workflow runs."""

from __future__ import annotations

import json
import time
from pathlib import Path

from tt_jax.run.files import METRICS, PROGRESS
from tt_jax.study import design, schedule


def generations_done(run: Path) -> int:
    """Generations a run folder has archived (its metrics.jsonl's lines; 0 where there is none yet)."""
    metrics = run / METRICS
    if not metrics.is_file():
        return 0
    with open(metrics, "rb") as f:
        return sum(1 for line in f if line.strip())


def reached(run: Path) -> tuple[int, int, float | None]:
    """(the generation a run has reached, archived or not: its progress.json, else what it archived; the
    generations it archived; seconds since progress.json was written, None without one)."""
    archived = generations_done(run)
    try:
        path = run / PROGRESS
        mark = json.loads(path.read_text())["generation"]
        return max(int(mark), archived), archived, max(0.0, time.time() - path.stat().st_mtime)
    except (OSError, ValueError, KeyError, TypeError):
        return archived, archived, None


def status(study: design.Study, looks: list[int], times, *, cores: int, plan_sha256: str | None = None) -> dict:
    """The study's state (module docstring). `looks`: seeds an arm at each look; `times`: each job's predicted
    seconds (`tt_jax.study.schedule.Times`, None where not measured), run on `cores` cores. A study decided
    without look records (the repository's workflow decides a catalog study in one step) is read from its
    results.json, where that was decided under the plan of hash `plan_sha256`."""
    results = Path(study.results)
    arms = {}
    for arm in study.arms:
        rows = []
        for seed in arm.seeds:
            run, export = Path(study.run_dir(arm.name, seed)), Path(study.export_dir(arm.name, seed))
            exported = (export / "export.json").is_file()
            done = study.generations if exported else 0  # a run folder elsewhere: its export says it is complete
            generation, archived, since = reached(run) if run.is_dir() else (done, done, None)
            rows.append(dict(seed=seed, generations=generation, archived=archived, updated_s_ago=since,
                             exported=exported,
                             measured=(results / f"seed{seed}.json").is_file()))
        arms[arm.name] = rows
    decided = []
    for k in range(1, len(looks) + 1):
        path = results / "looks" / f"look{k}.json"
        if not path.is_file():
            break
        decided.append(json.loads(path.read_text()))
    final = results / "results.json"
    if not decided and plan_sha256 is not None and final.is_file():
        result = json.loads(final.read_text())
        if result.get("plan_sha256") == plan_sha256 and result.get("stop"):
            last = result["looks"][-1]
            decided = [dict(look=last["look"], seeds=last["seeds"], stop=True, looks=result["looks"])]
    stopped = bool(decided) and decided[-1]["stop"]
    # the seeds the rule may still need: up to the next look not yet decided, or every look if none stopped it
    upto = len(decided) if stopped else min(len(decided) + 1, len(looks))
    look = [rows[:looks[upto - 1]] for rows in arms.values()]
    left = None if times is None or stopped else schedule.left(look, generations=study.generations,
                                                               group_size=study.group_size, times=times,
                                                               cores=cores, last=upto == len(looks))
    return dict(arms=arms, looks=looks, decided=[dict(look=d["look"], seeds=d["seeds"], stop=d["stop"],
                                                      words=d["looks"][-1]["words"]) for d in decided],
                stopped=stopped, next_look=None if stopped else upto, seconds_left=left)


def text(state: dict, figure) -> str:
    lines = []
    for arm, rows in state["arms"].items():
        started = [r for r in rows if r["generations"] > 0]
        lines.append(f"arm {arm}: {len(started)} of {len(rows)} seeds started (generations "
                     + (", ".join(f"{r['seed']}: {r['generations']}" for r in started) or "none") + f"); "
                     f"{sum(r['exported'] for r in rows)} exported, {sum(r['measured'] for r in rows)} measured")
        going = [r for r in started if not r["exported"] and r["updated_s_ago"] is not None]
        if going:  # a seed under way: where it is, what is archived, and how fresh that news is
            lines.append("  under way: " + ", ".join(
                f"seed {r['seed']} at generation {r['generations']} (archived {r['archived']}; "
                f"{figure(r['updated_s_ago'])} ago)" for r in going))
    for d in state["decided"]:
        words = ", ".join(f"{name}: {word}" for name, word in d["words"].items())
        lines.append(f"look {d['look']} ({d['seeds']} seeds an arm): {words}; "
                     + ("the study stops" if d["stop"] else "undecided rows remain"))
    if state["stopped"]:
        lines.append("decided: nothing left to run")
    else:
        k = state["next_look"]
        left = state["seconds_left"]
        lines.append(f"next: look {k} ({state['looks'][k - 1]} seeds an arm); time left for it "
                     + ("not measured" if left is None else f"about {figure(left)}") + " on this machine")
    return "\n".join(lines)


def report(folder, *, cores: int) -> str:
    """Where the study in `folder` stands, in words (`status`, `text`), from its files alone: its registered
    plan's looks and rows, its runs' progress, and the time left on `cores` cores (light: no JAX)."""
    from tt_jax import durations
    from tt_jax.study import plan as registry

    study = design.load(Path(folder), configs=False)
    plan, sha = registry.registered(study.plan, "plan", study.plan)
    plan = dict(plan, generations=study.generations)
    state = status(study, design.looks(study, plan)["looks"], schedule.job_times(plan, study), cores=cores,
                   plan_sha256=sha)
    return text(state, durations.figure)
