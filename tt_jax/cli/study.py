"""`tt-jax study studies/NAME`: measure a registered study's seeds and decide its claims (docs/studies.md).

Writes RESULTS/seed<N>.json per seed (kept and reused under the same plan, so a long measurement resumes seed by
seed), and, unless --measure-only, RESULTS/results.json (every claim: per-seed values, the decision rule's numbers,
the verdict, the plan's SHA-256), RESULTS/table.md, RESULTS/per_seed.md and RESULTS/forest.png. RESULTS is the
study's `results` folder (study.yaml)."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import add_progress, guarded, Parser, positive_int, progress, seed_list
from tt_jax.config import ConfigError
from tt_jax.study import decided, design, flow, seeds
from tt_jax.study.progress import report as status_report


def parser() -> Parser:
    p = Parser(prog="tt-jax study",
               writes="RESULTS/seed<N>.json per seed (reused under the same plan); RESULTS/results.json, table.md, "
                      "per_seed.md, forest.png and index.html; with --look K, RESULTS/looks/lookK.json; with "
                      "--readings, RESULTS/readings.json alone (RESULTS: the study's results folder)",
               takes=durations.takes("study", "a seed of 3,000 generations under the noise study's plan (the "
                                     "confirmatory measure without the addendum)") + "; seconds to decide",
               description="Measure a registered study's exports and decide every claim of its plan by the one "
                           "decision rule (docs/studies.md).")
    p.add_argument("study", type=Path, help="the study's folder (studies/NAME)")
    p.add_argument("--seeds", type=seed_list, default=None, help="measure only these seeds (default: all)")
    p.add_argument("--measure-only", action="store_true", help="measure the seeds without deciding")
    p.add_argument("--look", type=positive_int, default=None,
                   help="decide the looks up to K on their measured seeds and write RESULTS/looks/lookK.json (whether "
                        "the study stops there): the workflow's step between looks")
    p.add_argument("--status", action="store_true",
                   help="say where the study stands (per arm: runs started and their generations, exports, "
                        "measured seeds; the looks decided; the time left) and change nothing")
    p.add_argument("--readings", action="store_true",
                   help="read the decided results.json's comparison rows beyond their verdict (undefined seeds by "
                        "arm, the difference of means, --above, --undefined-as; tt_jax.study.readings: exploratory, "
                        "no alpha spent) into RESULTS/readings.json, and change nothing else")
    p.add_argument("--above", type=float, default=None, help="with --readings: the seeds of each arm above this value")
    p.add_argument("--undefined-as", type=float, default=None,
                   help="with --readings: the shift with undefined seeds counted as this value (e.g. 0)")
    add_progress(p)
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(sys.argv[1:] if argv is None else argv))


@guarded("tt-jax study")
def command(args) -> int:
    if args.status:  # tt_jax.cli.main answers it without setting up JAX (tt_jax.cli.study_status); here as well
        others = [o for o in ("seeds", "look", "above", "undefined_as") if getattr(args, o) is not None]
        if others or args.readings or args.measure_only:
            raise ConfigError(f"--status takes the study's folder alone (tt-jax study studies/NAME --status), got "
                              f"--{others[0].replace('_', '-') if others else 'readings or --measure-only'}")
        print(status_report(args.study, cores=os.cpu_count() or 1))
        return 0
    study = design.load(args.study)
    plug = design.plug(study)  # the model's catalogs and measurement
    plan = flow.load_plan(study, plug)
    if args.readings:
        return print_readings(decided.write_readings(study, above=args.above, undefined_as=args.undefined_as),
                              study)
    if args.above is not None or args.undefined_as is not None:
        raise ConfigError("--above and --undefined-as go with --readings")
    chosen = args.seeds if args.seeds is not None else seeds.measurable(study, plan)
    unknown = sorted(set(chosen) - set(study.seeds))
    if unknown:
        raise ConfigError(f"--seeds: {unknown} are no seeds of {study.folder} ({design.span(study.seeds)})")
    if args.seeds is not None and not args.measure_only:
        raise ConfigError("--seeds goes with --measure-only: the claims are decided on every seed of the study")
    # the results it compares with, read (or refused) before any seed is measured
    compared = [] if args.measure_only else decided.compared(study)
    runs = {s: seeds.checked_run(study, plan, s) for s in chosen}
    shown = not args.no_progress
    measured = seeds.measure(study, plan, runs=runs, plug=plug,
                             progress=lambda items, total, what, unit: progress(items, total, what, shown, unit))
    if args.measure_only:
        return 0
    if args.look is not None:
        record = decided.write_look(study, plan, measured=measured, look=args.look, plug=plug)
        print(f"look {args.look} ({record['seeds']} seeds an arm): " + (
            "the study stops" if record["stop"] else f"undecided rows remain: look {args.look + 1} is needed"))
        return 0
    result = decided.write_decided(study, plan, measured=measured, plug=plug, compared=compared,
                                   histories=lambda decided_on: {s: runs[s][1].history() for s in decided_on})
    out = Path(study.results)
    for r in result["claims"]:
        print(f"{r['family']} {r['name']}: {r['verdict']}" + ("" if r["kind"] == flow.NOT_TESTED else
                                                              f" ({r['summary_of']} {r['summary']:.3g}, "
                                                              f"p = {r['p_corrected']:.2g})"))
    print(f"{result['status']}; results in {out / 'results.json'} and {out / 'index.html'} (plan "
          f"{plan['sha256'][:12]})")
    return 0


def print_readings(numbers: dict, study: design.Study) -> int:
    for r in numbers["rows"]:
        d = r["difference_of_means"]
        p = "undefined" if r["undefined_p"] is None else f"{r['undefined_p']:.2g}"
        print(f"{r['name']} ({r['verdict']}, {r['look_seeds']} seeds an arm): undefined {r['undefined']} "
              f"(Fisher p {p})" + ("" if d is None else f"; difference of means {d['difference']:+.3f} "
                                                       f"{[round(v, 3) for v in d['interval']]}"))
    print(f"readings in {Path(study.results) / 'readings.json'} (exploratory: no verdict)")
    return 0
