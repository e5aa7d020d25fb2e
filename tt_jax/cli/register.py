"""`scripts/register.py studies/NAME`: register a study's plan before any of its seeds runs (docs/studies.md).

Checks study.yaml and plan.json (the arms, their seeds and configs, the claims against the catalogs, the bands,
the looks), prints whether the study can decide (n_min per row, the seeds an arm for 80 % power from a pilot or
an assumed effect, the plan's own power) and how long it will take, refuses a comparison whose hypothesis is
still new_study.py's placeholder, refuses a row below n_min unless --underpowered, refuses if a run or an export
of any of the study's seeds exists, and writes plan.sha256 beside the plan. A plan already registered is checked
against its hash: the same plan is registered already (exit 0), a changed one is refused, unless --amend while
none of its seeds has data."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax.cli import durations
from tt_jax.cli.args import guarded, Parser, positive_int
from tt_jax.config import ConfigError
from tt_jax.run.files import write_atomic
from tt_jax.study import common, design
from tt_jax.study import plan as registry
from tt_jax.turn_taking.analysis import study as tt_study
from tt_jax.turn_taking.analysis import study_power, study_template


def parser() -> Parser:
    p = Parser(prog="register.py", writes="STUDY/plan.sha256 (the plan's SHA-256); with --underpowered or --amend "
                                          "also the field they record in STUDY/plan.json",
               takes=durations.takes("register", "for the smoke study (it validates it and loads the claim catalog)")
               + "; with --pilot, seconds more to simulate",
               description="Register a study's plan: validate the study and its plan, say whether it can decide and "
                           "how long it takes, and commit the plan's hash before any of its seeds is evolved "
                           "(docs/studies.md).")
    p.add_argument("study", type=Path, help="the study's folder (studies/NAME, holding study.yaml and plan.json)")
    p.add_argument("--pilot", type=Path, default=None,
                   help="a decided study whose per-seed values are resampled for the power (e.g. studies/noise)")
    p.add_argument("--assume", default=None, metavar="ROW=EFFECT/SD,...",
                   help="an assumed effect and spread a row (a comparison's shift X - Y), instead of a pilot")
    p.add_argument("--shrink", type=float, default=1.0,
                   help="plan for this fraction of the pilot's effect (a pilot's effect is optimistic; e.g. 0.75)")
    p.add_argument("--studies", type=positive_int, default=1000, help="simulated studies for the power (1000)")
    p.add_argument("--nodes", type=positive_int, default=16, help="cluster nodes for the predicted time (16)")
    p.add_argument("--underpowered", action="store_true",
                   help="register rows whose arms have fewer seeds than n_min, and record that in the plan")
    p.add_argument("--amend", action="store_true",
                   help="re-register a changed plan while no run or export of its seeds exists; the old hash is "
                        "recorded in the plan's 'amends'")
    p.add_argument("--check-only", action="store_true", help="print the table; write nothing (but --power-json)")
    p.add_argument("--power-json", type=Path, default=None, metavar="FILE",
                   help="also write the table's numbers (n_min, power, seeds, time) to FILE")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("register.py")
def command(args) -> int:
    study = design.load(args.study)
    plan = registry.read(study.plan, "plan", "a study's hypotheses are its plan.json (docs/studies.md; "
                                             "scripts/new_study.py writes one)")
    full = tt_study.with_design(study, plan)  # the plan with study.yaml's arms, seeds and generations
    tt_study.check(study, full)
    want, have = registry.registration(study.plan)
    unwritten = [c["name"] for c in plan["claims"] if c.get("hypothesis") == study_template.HYPOTHESIS_PLACEHOLDER]
    if unwritten and want != have:
        raise ConfigError(f"{study.plan}: the hypothesis of {', '.join(unwritten)} is still new_study.py's "
                          f"placeholder {study_template.HYPOTHESIS_PLACEHOLDER!r}; write why X should lie on that side "
                          f"of Y in the plan's 'hypothesis', then register")
    if want == have:
        print(f"{study.plan} is registered already ({have[:12]}...)")
        if not args.check_only:  # --check-only still prints, and writes, the table of a registered plan
            return 0
    data = None if want == have else existing_data(study)
    if want not in (None, have) and not args.amend:
        raise ConfigError(registry.mismatch(study.plan, "plan", have, want) + "; restore it with git" + (
                              ", or register the new hypotheses as a new study with fresh seeds" if data else
                              ", or, as none of its seeds has run yet, re-register it with --amend"))
    if data:
        raise ConfigError(f"{data}; a plan is registered before any of its seeds runs" +
                          (": after data a changed plan is a new study with fresh seeds" if want else
                           ": choose fresh seeds"))
    t = study_power.table(study, full, tt_study.paper_claims(), per_seed(full, study), args.pilot,
                          args.assume, args.studies, args.shrink, args.nodes)
    print(study_power.text(t, durations.figure, durations.machine()))
    if args.power_json is not None:
        common.write_results(args.power_json.parent, args.power_json.stem, t)
    short = [r["name"] for r in t["rows"] if t["looks"]["looks"][-1] < r["n_min_last"]]
    if short and not args.underpowered and not set(short) <= set(plan.get("underpowered", [])):
        raise ConfigError(f"rows {', '.join(short)} have fewer seeds an arm ({t['looks']['looks'][-1]}) than "
                          f"their n_min ({', '.join(str(r['n_min_last']) for r in t['rows'] if r['name'] in short)}"
                          f"): they cannot be decided. Add seeds, or register with --underpowered to say so")
    if args.check_only:
        return 0
    if short:
        plan["underpowered"] = short
    if want is not None:  # --amend, before any data
        plan["amends"] = list(plan.get("amends", [])) + [want]
    if short or want is not None:
        write_atomic(study.plan, json.dumps(plan, indent=1) + "\n")
    have = registry.write_hash(study.plan)
    arms = ", ".join(f"{a.name} ({design.span(a.seeds)})" for a in study.arms)
    print(f"registered {study.plan}: SHA-256 {have}; {len(plan['claims'])} claims on arms {arms}"
          + (f"; amends {want[:12]}..." if want else "") + f". Commit {study.folder} now, before the first run: "
          f"snakemake --configfile {study.folder / design.STUDY_FILE} -c 2")
    return 0


def existing_data(study: design.Study) -> str | None:
    """The first run or export of the study's seeds that exists, said in words; None where none does."""
    for arm in study.arms:
        for seed in arm.seeds:
            for what, folder in (("run", study.run_dir(arm.name, seed)), ("export", study.export_dir(arm.name, seed))):
                if Path(folder).exists():
                    return f"seed {seed} of arm {arm.name!r} already has a {what} ({folder})"
    return None


def per_seed(plan: dict, study: design.Study) -> dict:
    """A seed's predicted seconds: evolving (the games of a generation of the study's group of seeds in one
    program, as generation_<S>seeds.json timed them for the nearest group size S that was timed, and its first
    call's compilation shared by the group) and measuring for what the plan's rows need (durations.json's study
    items). The archive's share is left out: 23 minutes for 10,000 generations of 4 seeds (the noise study's
    jobs) is the games' time alone, to a few per cent."""
    timed = durations.timed_group(study.group_size)
    games, first = (None, None) if timed is None else (durations.seed_generation(timed), durations.first_call(timed))
    evolve = None if None in (games, first) else study.generations * games + first / timed
    level = study_power.needs(plan)
    measure = durations.seconds({"history": "study_history", "dense": "study_dense", "all": "study"}[level])
    total = None if None in (evolve, measure) else evolve + measure
    return dict(evolve=evolve, measure=measure, total=total, needs=level, group=study.group_size, timed_as=timed)
