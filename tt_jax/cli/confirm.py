"""`tt-jax confirm RUN... --set confirmatory --out DIR`: the confirmatory study of docs/preregistration.md on the
exports of one of the plan's seed sets. A shim over the one study flow: the set is decided exactly as
`tt-jax study studies/confirmatory` (or `studies/exploratory`) decides it, with the runs' folder as the exports and
DIR as the results.

Writes DIR/seed<N>.json (the seed's measured numbers; kept and reused by a later call under the same plan, so a
long measurement resumes seed by seed), DIR/attractors/seed<N>.json (the addendum's measure of the seed, reused
likewise under the same addendum), DIR/results.json (every claim: per-seed effects and pairs, the decision
rule's numbers and the verdict, the plan's SHA-256), DIR/table.md, DIR/per_seed.md, DIR/forest.png (the forest
plot) and DIR/index.html (the study's page)."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import add_progress, by_seed, guarded, Parser, progress
from tt_jax.config import ConfigError
from tt_jax.run.archive import open_run
from tt_jax.study import decided, design, flow, seeds
from tt_jax.turn_taking.study import confirmatory


def parser() -> Parser:
    p = Parser(
        prog="tt-jax confirm",
        writes=(
            "OUT/seed<N>.json and OUT/attractors/seed<N>.json per seed (reused by a later call under the "
            "same plan), OUT/results.json, OUT/table.md, OUT/per_seed.md, OUT/forest.png and OUT/index.html (and "
            "OUT/comparison.md with --compare); the runs must be the whole --set (any of it with --measure-only): "
            "confirmatory is seeds 8-31, exploratory seeds 0-7 (the plan's sets), each of 10,000 generations"
        ),
        takes=(
            f"to measure a seed, {durations.measure_text() or durations.NOT_MEASURED}; to decide a set "
            f"whose seeds are all measured, {durations.of('decide')} (start-up included); on "
            f"{durations.machine()}"
        ),
        description="The confirmatory study (docs/preregistration.md): measure each seed's export by the "
        "registered plan and decide every claim by its one rule, as tt-jax study studies/SET does.",
    )
    p.add_argument("runs", type=Path, nargs="+", help="exports (or run folders), one per seed of the set")
    p.add_argument("--set", choices=("confirmatory", "exploratory"), required=True,
                   help="which of the plan's seed sets the runs are (each set is analysed apart, never pooled)")
    p.add_argument("--out", type=Path, required=True, help="folder of the results")
    p.add_argument(
        "--plan",
        type=Path,
        default=confirmatory.PLAN,
        help=f"the registered plan (default {confirmatory.PLAN}; its SHA-256 must match the .sha256 beside it)",
    )
    p.add_argument("--addendum", type=Path, default=confirmatory.ADDENDUM,
                   help=f"the registered addendum to the plan (default {confirmatory.ADDENDUM}, docs/preregistration-"
                        "addendum.md; its SHA-256 must match addendum.sha256 beside it): three attractors")
    add_progress(p)
    p.add_argument("--measure-only", action="store_true",
                   help="measure the seeds (DIR/seed<N>.json) without the across-seed analysis")
    p.add_argument("--compare", type=Path, metavar="EARLIER_JSON",
                   help="also write DIR/comparison.md: each claim's verdict beside the words the earlier rule gave "
                        "it on the exploratory seeds (frozen: docs/results/evidence/earlier_rule.json)")
    p.add_argument("--compare-exploratory", type=Path, metavar="RESULTS_JSON",
                   help="with --compare: also the exploratory set's verdicts under the plan (its results.json)")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax confirm")
def command(args) -> int:
    if args.compare_exploratory and not args.compare:
        raise ConfigError("--compare-exploratory goes with --compare EARLIER_JSON (the earlier rule's words, "
                          "docs/results/evidence/earlier_rule.json)")
    registered = confirmatory.load_plan(args.plan)
    listed = by_seed(args.runs, [open_run(r) for r in args.runs])
    study = as_study(args, registered, listed)
    plug = design.plug(study)
    plan = flow.load_plan(study, plug)
    previous = args.out / "results.json"
    if previous.exists() and json.loads(previous.read_text()).get("plan_sha256") != plan["sha256"]:
        raise ConfigError(f"{previous} was computed under another plan; write to a new --out")
    if not args.measure_only and len(listed) != len(study.seeds):
        missing = sorted(set(study.seeds) - {r.seed for _, r in listed})
        raise ConfigError(f"the {args.set} set is seeds {design.span(study.seeds)}; missing {missing} (measure what "
                          f"there is with --measure-only)")
    # the results it compares with, read (or refused) before any seed is measured
    compared = [] if args.measure_only else decided.compared(study)
    runs = {r.seed: seeds.checked_run(study, plan, r.seed) for _, r in listed}
    shown = not args.no_progress
    measured = seeds.measure(study, plan, runs=runs, plug=plug,
                             progress=lambda items, total, what, unit: progress(items, total, what, shown, unit))
    if args.measure_only:
        return 0
    result = decided.write_decided(study, plan, measured=measured, plug=plug, compared=compared,
                                   histories=lambda on: {s: runs[s][1].history() for s in on})
    for r in result["claims"]:
        tested = "" if r["kind"] == flow.NOT_TESTED else f" ({r['k']} of {r['n']}, p = {flow.fmt(r['p_corrected'])})"
        print(f"{r.get('section', r['family'])} {r['name']}: {r['verdict']}{tested}")
    print(f"results in {args.out / 'results.json'} (plan {plan['sha256'][:12]})")
    return 0


def as_study(args, plan: dict, listed: list[tuple]) -> design.Study:
    """The set as the study studies/SET is (its study.yaml), with the runs given as its exports and --out as its
    results; refused unless the runs are seeds of the set."""
    wanted = plan["seeds"][args.set]
    stray = sorted({r.seed for _, r in listed} - set(wanted))
    if stray:
        raise ConfigError(f"seeds {stray} are not in the plan's {args.set} set ({wanted[0]}-{wanted[-1]}); the sets "
                          f"are analysed apart")
    compare = ()
    if args.compare:
        compare = (("exploratory, earlier rule", str(args.compare)),)
        if args.compare_exploratory:
            compare += (("exploratory, plan's rule", str(args.compare_exploratory)),)
    return design.Study(folder=Path("studies") / args.set, name=args.set, generations=plan["seeds"]["generations"],
                        group_size=4, runs=f"checkpoints/{args.set}", exports="", results=str(args.out),
                        export_options="", arms=(design.Arm("default", {}, tuple(wanted)),), plan_file=args.plan,
                        plan_set=args.set, addendum=args.addendum, compare=compare, flat=True, runs_record_plan=False,
                        listed=tuple((r.seed, str(p)) for p, r in listed))
