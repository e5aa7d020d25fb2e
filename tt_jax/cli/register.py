"""`tt-jax register studies/NAME`: register a study's plan before any of its seeds runs (docs/studies.md).

Checks study.yaml and plan.json (the arms, their seeds and configs, the claims against the catalogs, the bands,
the looks), prints whether the study can decide (n_min per row, the seeds an arm for 80 % power from a pilot or
an assumed effect, the plan's own power) and how long it will take, refuses a comparison whose hypothesis is
still new_study.py's placeholder, refuses if a run or an export of any of the study's seeds exists, refuses what
cannot answer (a row below n_min or below 0.8 power, or a look that decides no row, unless --underpowered; no
power source, unless --no-power REASON; seeds another study used, unless --reuse-seeds; each flag recorded in the
plan), and writes plan.sha256 beside the plan. A plan already registered is checked
against its hash: the same plan is registered already (exit 0), a changed one is refused, unless --amend while
none of its seeds has data."""

from __future__ import annotations

import json
import os
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import guarded, Parser, positive_int
from tt_jax.config import ConfigError
from tt_jax.run.files import write_atomic
from tt_jax.study import common, design, flow, power_table, registration, schedule
from tt_jax.study import plan as registry


def parser() -> Parser:
    p = Parser(prog="tt-jax register", writes="STUDY/plan.sha256 (the plan's SHA-256); with --underpowered or --amend "
                                          "also the field they record in STUDY/plan.json",
               takes=durations.takes("register", "for the smoke study (it validates it and loads the claim catalog)")
               + "; with --pilot, seconds more to simulate",
               description="Register a study's plan: validate the study and its plan, say whether it can decide and "
                           "how long it takes, and commit the plan's hash before any of its seeds is evolved "
                           "(docs/studies.md).")
    p.add_argument("study", type=Path, help="the study's folder (studies/NAME, holding study.yaml and plan.json)")
    p.add_argument("--pilot", type=Path, default=None,
                   help="a decided study whose per-seed values are resampled for the power (e.g. studies/noise)")
    p.add_argument("--pilot-arms", default=None, metavar="OURS=PILOTS,...",
                   help="which pilot arm each of our arms is (e.g. high=noise_0.2,low=noise_0.05); by default the "
                        "pilot's arm of the same name, else the one with the same config")
    p.add_argument("--assume", default=None, metavar="ROW=EFFECT/SD,...",
                   help="an assumed effect and spread a row (a comparison's shift X - Y), instead of a pilot")
    p.add_argument("--shrink", type=float, default=1.0,
                   help="plan for this fraction of the pilot's effect (a pilot's effect is optimistic; e.g. 0.75)")
    p.add_argument("--studies", type=positive_int, default=1000, help="simulated studies for the power (1000)")
    p.add_argument("--nodes", type=positive_int, default=16, help="cluster nodes for the predicted time (16)")
    p.add_argument("--cores", type=positive_int, default=os.cpu_count() or 1,
                   help="cores of the machine the study will run on (`tt-jax study run -c N`), for the predicted "
                        "time (default: this machine's)")
    p.add_argument("--underpowered", action="store_true",
                   help="register rows whose arms have fewer seeds than n_min or whose simulated power is below 0.8, "
                        "and looks that can decide no row, and record them in the plan")
    p.add_argument("--amend", action="store_true",
                   help="re-register a changed plan while no run or export of its seeds exists; the old hash is "
                        "recorded in the plan's 'amends'")
    p.add_argument("--no-power", default=None, metavar="REASON",
                   help="register without a power source (no --pilot or --assume), saying why; recorded in the plan "
                        "as 'no_power'")
    p.add_argument("--reuse-seeds", action="store_true",
                   help="register seeds another study under the same folder, or the confirmatory study, already "
                        "used; recorded in the plan as 'reuses_seeds'")
    p.add_argument("--check-only", action="store_true", help="print the table; write nothing (but --power-json)")
    p.add_argument("--power-json", type=Path, default=None, metavar="FILE",
                   help="also write the table's numbers (n_min, power, seeds, time) to FILE")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax register")
def command(args) -> int:
    study = design.load(args.study)
    if study.plan_set is not None:  # a catalog was registered by its own commit; nothing here may rewrite its hash
        raise ConfigError(f"{study.folder} reads the registered catalog {study.plan} at its {study.plan_set!r} set: "
                          f"registered already (its .sha256, committed before its runs); tt-jax register registers "
                          f"a study's own plan.json, and tt-jax study {study.folder} decides this one")
    plan = registry.read(study.plan, "plan", "a study's hypotheses are its plan.json (docs/studies.md; "
                                             "tt-jax new-study writes one)")
    plug = design.plug(study)  # the model's catalogs, checks, power table and the seeds its studies used
    full = flow.with_design(study, plan)  # the plan with study.yaml's arms, seeds and generations
    flow.check(study, full, plug)
    want, have = registry.registration(study.plan)
    unwritten = [c["name"] for c in plan["claims"] if c.get("hypothesis") == plug.HYPOTHESIS_PLACEHOLDER]
    if unwritten and want != have:
        raise ConfigError(f"{study.plan}: the hypothesis of {', '.join(unwritten)} is still tt-jax new-study's "
                          f"placeholder {plug.HYPOTHESIS_PLACEHOLDER!r}; write why X should lie on that side "
                          f"of Y in the plan's 'hypothesis', then register")
    if want == have:
        print(f"{study.plan} is registered already ({have[:12]}...)")
        if not args.check_only:  # --check-only still prints, and writes, the table of a registered plan
            return 0
    data = None if want == have else registration.existing_data(study)
    if want not in (None, have) and not args.amend:
        when = " (its seeds have data)" if data else " (none of its seeds has run yet: re-register it with --amend)"
        raise ConfigError(registry.mismatch(study.plan, "plan", have, want) + "; " + registry.AFTER_A_CHANGE + when)
    if data:
        raise ConfigError(f"{data}; a plan is registered before any of its seeds runs" +
                          (f": {registry.AFTER_A_CHANGE}" if want else ": choose fresh seeds"))
    if args.no_power is not None and not args.no_power.strip():
        raise ConfigError("--no-power: give the reason there is no power source, e.g. --no-power 'a test of the "
                          "machinery'")
    if args.pilot_arms is not None and args.pilot is None:
        raise ConfigError("--pilot-arms goes with --pilot")
    t = power_table.table(study, full, plug=plug, per_seed=schedule.seed_times(full, study), pilot_folder=args.pilot,
                          assume=args.assume, studies=args.studies, shrink=args.shrink, nodes=args.nodes,
                          pilot_arm_map=args.pilot_arms, job_times=schedule.job_times(full, study), cores=args.cores)
    print(power_table.text(t, durations.figure, durations.machine()))
    if args.power_json is not None:
        common.write_results(args.power_json.parent, args.power_json.stem, t)
    if want == have:  # a registered plan's table, printed again: nothing to refuse
        return 0
    found = registration.refusals(study, plan, t=t, underpowered=args.underpowered, no_power=args.no_power,
                                  reuse_seeds=args.reuse_seeds)
    if args.check_only:
        return 0
    before = dict(plan)
    plan = registration.with_records(plan, t, found=found, no_power=args.no_power, amends=want)
    if plan != before or want is not None:
        write_atomic(study.plan, json.dumps(plan, indent=1) + "\n")
    have = registry.write_hash(study.plan)
    arms = ", ".join(f"{a.name} ({design.span(a.seeds)})" for a in study.arms)
    claims = f"{len(plan['claims'])} claim" + ("s" if len(plan["claims"]) != 1 else "")
    print(f"registered {study.plan}: SHA-256 {have}; {claims} on arms {arms}"
          + (f"; amends {want[:12]}..." if want else "") + f". Commit {study.folder} now, before the first run: "
          f"tt-jax study run {study.folder} -c 2")
    return 0
