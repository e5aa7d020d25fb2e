"""Can a study decide, and how long will it take? The table `tt-jax register` prints before a study is registered
(docs/studies.md, "Can it decide?"): per row n_min at each look, the seeds an arm for 80 % power from a pilot or
an assumed effect, whether the measure can be defined at the plan's generations, the power and expected seeds of
the plan's own looks; and the predicted wall time, from the measured durations. Model-free: what the model knows
(when a measure can be defined, what a pilot's value means at our generations) comes from its study plug."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from tt_jax.config import ConfigError
from tt_jax.study import decision, design, power, schedule
from tt_jax.study import plan as registry


def rows_of(plan: dict, catalog: dict) -> list[power.Row]:
    out = []
    for r in plan["claims"]:
        if r["kind"] == "comparison":
            out.append(power.Row(r["name"], r["family"], "comparison", tuple(r["arms"]), r["direction"], 0.0,
                                 r["band"]))
        else:
            c = catalog[r["claim"]]
            out.append(power.Row(r["name"], r["family"], "paper", (r["arm"],), c["direction"], c["null"], c["band"],
                                 c["kind"]))
    return out


def family_sizes(plan: dict) -> dict:
    sizes: dict = {}
    for r in plan["claims"]:
        sizes[r["family"]] = sizes.get(r["family"], 0) + 1
    return sizes


def row_n_min(row: power.Row, m: int, alpha: float) -> int:
    return decision.two_group_n_min(m, alpha) if row.kind == "comparison" else decision.n_min(m, alpha)


def pilot_result(pilot_folder: Path) -> dict:
    """A decided study's results.json (in its results/ or the folder itself)."""
    path = Path(pilot_folder) / "results" / "results.json"
    if not path.is_file():
        path = Path(pilot_folder) / "results.json"
    if not path.is_file():
        raise ConfigError(f"--pilot {pilot_folder}: no results.json there or in its results/; the pilot is a "
                          f"decided study (tt-jax study)")
    return json.loads(path.read_text())


def pilot_study(pilot_folder: Path) -> design.Study | None:
    """The pilot's study.yaml, where it has one that loads (its arms' configs and generations); else None."""
    try:
        return design.load(Path(pilot_folder))
    except ConfigError:
        return None


def pilot_arms(study: design.Study, pilot_folder: Path, *, given: str | None = None, result: dict | None = None,
               pilot: design.Study | None = None) -> dict:
    """{our arm: the pilot's arm} that --pilot-arms OURS=PILOTS,... gives, else the pilot's arm of the same name,
    else the one pilot arm whose config is ours (the same overrides or file); an arm matched by none is left out.
    `result` and `pilot`: the pilot's results.json and study, where the caller has read them already."""
    names = list((result or pilot_result(pilot_folder))["arms"])
    out = {}
    if given:
        for part in given.split(","):
            ours, _, theirs = (x.strip() for x in part.partition("="))
            if ours not in [a.name for a in study.arms]:
                raise ConfigError(f"--pilot-arms {part}: {ours!r} is no arm of {study.folder} "
                                  f"({', '.join(a.name for a in study.arms)})")
            if theirs not in names:
                raise ConfigError(f"--pilot-arms {part}: {theirs!r} is no arm of the pilot {pilot_folder} "
                                  f"({', '.join(names)})")
            out[ours] = theirs
    pilot = pilot_study(pilot_folder) if pilot is None else pilot
    for arm in study.arms:
        if arm.name in out:
            continue
        if arm.name in names:
            out[arm.name] = arm.name
        elif pilot is not None:
            same = [a.name for a in pilot.arms if a.config == arm.config and a.name in names]
            if len(same) == 1:
                out[arm.name] = same[0]
    return out


def pilot_differences(study: design.Study, plan: dict, *, pilot_folder: Path, arms: dict,
                      pilot: design.Study | None = None) -> list[str]:
    """How the pilot's seeds were made differently from the study's: generations, sampling, arms' configs
    (`pilot`: the pilot's study, where the caller has read it already)."""
    pilot = pilot_study(pilot_folder) if pilot is None else pilot
    if pilot is None:
        return [f"{pilot_folder} has no study.yaml that loads: its generations and configs cannot be compared"]
    out = []
    if pilot.generations != study.generations:
        out.append(f"generations {pilot.generations} in the pilot, {study.generations} here")
    try:
        theirs = registry.read(pilot.plan)  # its sampling, as written (a changed pilot plan is the pilot's to say)
    except ConfigError:
        theirs = None
    if theirs is not None and "sampling" in theirs and theirs["sampling"] != plan.get("sampling"):
        keys = sorted(k for k in set(theirs["sampling"]) | set(plan["sampling"])
                      if theirs["sampling"].get(k) != plan["sampling"].get(k))
        out.append("sampling " + ", ".join(f"{k} {theirs['sampling'].get(k)} in the pilot, {plan['sampling'].get(k)} "
                                           f"here" for k in keys))
    for ours, name in arms.items():
        mine, pilots = study.arm(ours).config, pilot.arm(name).config
        if mine != pilots:
            out.append(f"arm {ours}'s config {json.dumps(mine)}, the pilot's {name} {json.dumps(pilots)}")
    return out


def pilot_values(plan: dict, pilot_folder: Path, *, arms: dict | None = None, result: dict | None = None,
                 plug) -> dict:
    """{row name: {arm: {seed: value}}} from a decided study's results.json: each row's pilot row is the one that
    measures the same thing (a comparison: the same measure on the pilot's arms that `arms` maps ours to, by
    default those of the same names; a paper claim: the same claim on its arm's), keyed by our arms' names.
    `result`: the pilot's results.json, where the caller has read it already."""
    decided = (result or pilot_result(pilot_folder))["claims"]
    out = {}
    for spec in plan["claims"]:
        ours = spec["arms"] if spec["kind"] == "comparison" else [spec["arm"]]
        theirs = [(arms or {}).get(a, a) for a in ours]
        if spec["kind"] == "comparison":
            match = [{a: {int(s): v for s, v in r["per_arm"][t].items()} for a, t in zip(ours, theirs)}
                     for r in decided if r["kind"] == "comparison" and r["measure"] == spec["measure"]
                     and sorted(r["arms"]) == sorted(theirs)]
        else:
            match = [{ours[0]: {int(s): v["effect"] for s, v in r["per_seed"].items()}} for r in decided
                     if r["kind"] == "paper" and r["claim"] == spec["claim"] and r["arm"] == theirs[0]]
        if not match:
            raise ConfigError(f"--pilot {pilot_folder}: no row measures what {spec['name']!r} does (the same measure "
                              f"or claim on the pilot's arms {', '.join(theirs)}); map our arms to the pilot's with "
                              f"--pilot-arms OURS=PILOTS,..., or plan it with --assume instead")
        out[spec["name"]] = {a: plug.pilot_value(spec, plan, seeds) for a, seeds in match[0].items()}
    return out


def assumed(text: str, rows: list[power.Row]) -> dict:
    """--assume ROW=EFFECT/SD[,ROW=EFFECT/SD]: {row name: (effect, sd)}."""
    out = {}
    for part in text.split(","):
        name, _, numbers = part.partition("=")
        effect, _, sd = numbers.partition("/")
        try:
            out[name.strip()] = (float(effect), float(sd))
        except ValueError:
            raise ConfigError(f"--assume: ROW=EFFECT/SD, e.g. regular_fraction_a_vs_b=0.2/0.3, got {part!r}") from None
    missing = [r.name for r in rows if r.name not in out]
    if missing:
        raise ConfigError(f"--assume: no effect for {', '.join(missing)}; give every row ROW=EFFECT/SD")
    return out


def defined_note(spec: dict, plan: dict, pilot: dict | None, *, plug) -> str:
    """Whether the row's measure can be defined at the plan's generations, where the model (`plug.defined_notes`)
    or the pilot tells."""
    notes = list(plug.defined_notes(spec, plan, pilot=pilot is not None))
    if pilot is not None:
        for arm, values in pilot.items():
            rate = power.undefined_rate(list(values.values()))
            if rate > 0:
                notes.append(f"undefined on {round(rate * len(values))} of {len(values)} pilot seeds of {arm}")
    return "; ".join(notes) if notes else "defined on every pilot seed" if pilot is not None else "-"


def table(study: design.Study, plan: dict, *, plug, per_seed: dict, pilot_folder=None, assume: str | None = None,
          studies: int = 1000, shrink: float = 1.0, nodes: int = 16, pilot_arm_map: str | None = None,
          job_times=None, cores: int = 2) -> dict:
    """Everything register.py prints: per row n_min (first and last look), the simulated seeds for 80 % power,
    the plan's own power; the predicted time from `per_seed` ({evolve, measure, total}: a seed's predicted
    seconds, None where not measured) and `job_times` (`tt_jax.study.schedule.Times`, or None where not
    measured: the workflow's jobs on `cores` cores here, and on `nodes` cluster nodes one seed a job). Returns
    a dict (the text is `text(...)`)."""
    rows = rows_of(plan, plug.paper_claims())
    sizes = family_sizes(plan)
    seq = design.looks(study, plan)
    alpha = plan["rule"]["alpha"]
    pilot = draw = None
    mapped, differences = {}, []
    if pilot_folder is not None:
        result, made = pilot_result(pilot_folder), pilot_study(pilot_folder)  # read once, for the three below
        mapped = pilot_arms(study, pilot_folder, given=pilot_arm_map, result=result, pilot=made)
        pilot = pilot_values(plan, pilot_folder, arms=mapped, result=result, plug=plug)
        differences = pilot_differences(study, plan, pilot_folder=pilot_folder, arms=mapped, pilot=made)
        draw = power.from_pilot(rows, pilot, shrink)
    elif assume is not None:
        draw = power.from_assumption(rows, assumed(assume, rows))
    no_effect = decision.NoEffect.of(plan["rule"])
    found = plan_power = at_zero = None
    if draw is not None:
        found = power.seeds_for_power(rows, draw, alpha=alpha, family_sizes=sizes, studies=max(200, studies // 2),
                                      no_effect=no_effect)
        plan_power = power.simulate(rows, draw, looks=seq["looks"], alphas=seq["alphas"], family_sizes=sizes,
                                    studies=studies, no_effect=no_effect)
        if any(power.drawn(r, no_effect) for r in rows):  # how often the plan can say "no effect" where there is none
            zero = (power.from_pilot(rows, pilot, 0.0) if pilot is not None else
                    power.from_assumption(rows, {k: (0.0, sd) for k, (_, sd) in assumed(assume, rows).items()}))
            at_zero = power.simulate(rows, zero, looks=seq["looks"], alphas=seq["alphas"], family_sizes=sizes,
                                     studies=studies, seed=1,
                                     no_effect=no_effect)
    out_rows = []
    for spec, row in zip(plan["claims"], rows):
        m = sizes[row.family]
        out_rows.append(dict(name=row.name, m=m, n_min_first=row_n_min(row, m, seq["alphas"][0]),
                             n_min_last=row_n_min(row, m, seq["alphas"][-1]), band=row.band,
                             n_min_looks=[row_n_min(row, m, a) for a in seq["alphas"]],
                             n_min_single=row_n_min(row, m, alpha),
                             seeds_for_80=None if found is None else found["seeds"][row.name],
                             power=None if plan_power is None else plan_power["reproduced"][row.name],
                             no_effect_at_zero=None if at_zero is None else at_zero["no_effect"][row.name],
                             defined=defined_note(spec, plan, None if pilot is None else pilot[row.name],
                                                  plug=plug)))
    seeds = sum(len(a.seeds) for a in study.arms)
    first = seq["looks"][0] * len(study.arms)
    expected = None if plan_power is None else plan_power["expected_seeds"] * len(study.arms)
    unit = per_seed["total"]
    time = dict(per_seed=per_seed, seconds_per_seed=unit, seeds_max=seeds, seeds_first_look=first,
                seeds_expected=expected, nodes=nodes, cores=cores, jobs=None if job_times is None else vars(job_times),
                **wall_times(study, seq["looks"], times=job_times, cores=cores, nodes=nodes,
                             stopped_at=None if plan_power is None else plan_power["stopped_at"]))
    return dict(looks=seq, rows=out_rows, pilot_arms=mapped, pilot_differences=differences,
                source=("pilot " + str(pilot_folder)) if pilot_folder is not None else
                ("assumed " + assume) if assume else None, shrink=shrink, studies=studies,
                plan_power=plan_power, time=time)


def wall_times(study: design.Study, looks: list[int], *, times, cores: int, nodes: int,
               stopped_at: list[float] | None) -> dict:
    """The study's predicted wall time (`tt_jax.study.schedule`): stopping at the first look, at the last, as
    expected from the simulated stops, and on `nodes` cluster nodes (a job a seed, each on a node of its own)."""
    if times is None:
        return dict(here_first_look=None, here_max=None, here_expected=None, cluster_max=None)
    arms = [list(a.seeds) for a in study.arms]
    at = lambda k, *, size=study.group_size, on=cores, t=times: schedule.wall(
        schedule.jobs(arms, looks, upto=k, generations=study.generations, group_size=size, times=t), on)
    alone = dataclasses.replace(times, threads={stage: 1 for stage in times.threads})  # a node a job
    return dict(here_first_look=at(1), here_max=at(len(looks)),
                here_expected=None if stopped_at is None else sum(p * at(k) for k, p in enumerate(stopped_at, 1)),
                cluster_max=at(len(looks), size=1, on=nodes, t=alone))


def text(t: dict, figure, machine: str) -> str:
    """The table as register.py prints it; `figure` writes a duration, `machine` names where they were measured."""
    seq = t["looks"]
    looks = ", ".join(f"{n} (alpha {a:.4g})" for n, a in zip(seq["looks"], seq["alphas"]))
    lines = [f"looks, seeds an arm: {looks}" + (f"; spending {seq['spending']}" if seq["spending"] else ""),
             f"power from: {t['source'] or 'nothing (give --pilot STUDY or --assume ROW=EFFECT/SD)'}"
             + (f", effects shrunk to {t['shrink']:g} of the pilot's" if t["source"] and t["shrink"] != 1 else "")
             + (f", {t['studies']} simulated studies" if t["source"] else "")
             + ("; arms " + ", ".join(f"{a} as the pilot's {p}" for a, p in t["pilot_arms"].items() if a != p)
                if any(a != p for a, p in t.get("pilot_arms", {}).items()) else ""),
             *(["the pilot differs: " + "; ".join(t["pilot_differences"])] if t.get("pilot_differences") else []),
             "| row | m | n_min (first look, last look) | seeds an arm for 80 % power (one look) | power of this plan "
             "| 'no effect' where the shift is 0 | defined |", "|---|---|---|---|---|---|---|"]
    for r in t["rows"]:
        n80 = "-" if t["source"] is None else (r["seeds_for_80"] if r["seeds_for_80"] is not None else "over 64")
        pw = "-" if r["power"] is None else f"{r['power']:.2f}"
        zero = r.get("no_effect_at_zero")
        none = ("-" if t["source"] is None else f"{zero:.2f}" if zero is not None else
                "undefined (a bootstrap interval is not simulated)" if r.get("band") else "- (no band)")
        lines.append(f"| {r['name']} | {r['m']} | {r['n_min_first']}, {r['n_min_last']} | {n80} | {pw} | {none} | "
                     f"{r['defined']} |")
    p = t["plan_power"]
    if p is not None:
        stops = ", ".join(f"look {k + 1}: {s:.2f}" for k, s in enumerate(p["stopped_at"]))
        counted = any(r.get("no_effect_at_zero") is not None for r in t["rows"])
        lines.append(f"stops at (fraction of simulated studies) {stops}; expected seeds an arm "
                     f"{p['expected_seeds']:.1f}" + ("" if counted else " (no early stop for 'no effect' counted)"))
    tm = t["time"]
    f = figure
    if tm["seconds_per_seed"] is None or tm["jobs"] is None:
        lines.append("time: not measured (tt_jax/data/benchmarks/ lacks the evolve, measure or job figures)")
    else:
        ps, jobs = tm["per_seed"], tm["jobs"]
        timed = "" if ps["timed_as"] in (None, ps["group"]) else f", timed as groups of {ps['timed_as']}"
        lines.append(f"time, on {machine}, with {tm['cores']} cores: the first look ({tm['seeds_first_look']} "
                     f"seeds) {f(tm['here_first_look'])}, every look ({tm['seeds_max']} seeds) {f(tm['here_max'])}"
                     + ("" if tm["here_expected"] is None else f", expected {f(tm['here_expected'])}")
                     + f"; on {tm['nodes']} cluster nodes, one seed a job, at most {f(tm['cluster_max'])}. Each seed "
                     f"evolves {f(ps['evolve'])} in groups of {ps['group']}{timed} and is measured for {ps['needs']} "
                     f"in {f(jobs['measure'])}; an evolve job starts in {f(jobs['evolve_start'])}, an export takes "
                     f"{f(jobs['export'])}, a look {f(jobs['look'])}, the decision {f(jobs['decide'])}")
    return "\n".join(lines)
