"""`tt-jax confirm RUN... --set confirmatory --out DIR`: the confirmatory study of docs/preregistration.md
on the exports of one seed set, by the registered plan only (`tt_jax.turn_taking.study.confirmatory`).

Writes DIR/seed<N>.json (the seed's measured numbers; kept and reused by a later call under the same plan, so a
long measurement resumes seed by seed), DIR/attractors/seed<N>.json (the addendum's measure of the seed, reused
likewise under the same addendum), DIR/results.json (every claim: per-seed effects and pairs, the decision
rule's numbers and the verdict, the plan's SHA-256), DIR/table.md, DIR/per_seed.md and DIR/forest.png (the forest
plot)."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import add_progress, by_seed, guarded, Parser, progress
from tt_jax.config import ConfigError
from tt_jax.run.archive import ArchiveError, open_run, write_atomic
from tt_jax.study import common, forest
from tt_jax.study.words import Word
from tt_jax.turn_taking.analysis import attractors
from tt_jax.turn_taking.study import confirmatory
from tt_jax.turn_taking.study.confirmatory_measure import measure_seed, STAGES


def parser() -> Parser:
    p = Parser(
        prog="tt-jax confirm",
        writes=(
            "OUT/seed<N>.json and OUT/attractors/seed<N>.json per seed (reused by a later call under the "
            "same plan), OUT/results.json, OUT/table.md, OUT/per_seed.md and OUT/forest.png (and OUT/comparison.md "
            "with --compare); the runs must be the whole --set (any of it with --measure-only): confirmatory is "
            "seeds 8-31, exploratory seeds 0-7 (the plan's sets), each of 10,000 generations"
        ),
        takes=(
            f"to measure a seed, {durations.measure_text() or durations.NOT_MEASURED}; to decide a set "
            f"whose seeds are all measured, {durations.of('decide')} (start-up included); on "
            f"{durations.machine()}"
        ),
        description="The confirmatory study (docs/preregistration.md): measure each "
        "seed's export by the registered plan and decide every claim by its one rule.",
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
    plan = confirmatory.load_plan(args.plan)
    addendum = confirmatory.load_addendum(args.addendum, plan)
    listed = checked_runs(args, plan)
    compared = compared_results(args)
    previous = args.out / "results.json"
    if previous.exists() and json.loads(previous.read_text()).get("plan_sha256") != plan["sha256"]:
        raise ConfigError(f"{previous} was computed under another plan; write to a new --out")
    measured, added = measure_seeds(args, listed, plan, addendum)
    if args.measure_only:
        return 0
    result = decide_and_write(args, [p for p, _ in listed], plan, addendum, measured, added, compared)
    print_summary(args, result, plan)
    return 0


def checked_runs(args, plan: dict) -> list[tuple]:
    """The runs as (path, run) pairs in seed order, refused unless they are one run per seed of the plan's --set
    (any of it with --measure-only), each of the plan's generations."""
    listed = by_seed(args.runs, [open_run(r) for r in args.runs])
    seeds = [r.seed for _, r in listed]
    wanted = plan["seeds"][args.set]
    if not set(seeds) <= set(wanted):
        raise ConfigError(f"seeds {sorted(set(seeds) - set(wanted))} are not in the plan's {args.set} set "
                          f"({wanted[0]}-{wanted[-1]}); the sets are analysed apart")
    if not args.measure_only and sorted(seeds) != sorted(wanted):
        raise ConfigError(f"the {args.set} set is seeds {wanted[0]}-{wanted[-1]}; missing "
                          f"{sorted(set(wanted) - set(seeds))} (measure what there is with --measure-only)")
    last = plan["seeds"]["generations"] - 1
    for path, run in listed:
        if int(run.generations[-1]) != last:
            raise ArchiveError(f"{path} ends at generation {int(run.generations[-1])}; the plan reads runs of "
                               f"{last + 1} generations (resume it with tt-jax evolve --resume)")
    return listed


def compared_results(args) -> list[dict]:
    """The results JSONs of --compare and --compare-exploratory (those given), each with its 'claims' list."""
    if args.compare_exploratory and not args.compare:
        raise ConfigError("--compare-exploratory goes with --compare EARLIER_JSON (the earlier rule's words, "
                          "docs/results/evidence/earlier_rule.json)")
    compared = []
    for option, file in (("--compare", args.compare), ("--compare-exploratory", args.compare_exploratory)):
        if file is None:
            continue
        try:
            compared.append(json.loads(file.read_text(encoding="utf-8")))
        except FileNotFoundError:
            raise ArchiveError(f"{option} {file}: no such file") from None
        except (OSError, ValueError) as err:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
            raise ArchiveError(f"{option} {file}: not a readable results JSON ({err})") from None
        if not isinstance(compared[-1], dict) or not isinstance(compared[-1].get("claims"), list):
            raise ArchiveError(f"{option} {file}: no 'claims' list (pass "
                               "docs/results/evidence/earlier_rule.json or results.json of tt-jax confirm)")
    return compared


def measure_seeds(args, listed: list[tuple], plan: dict, addendum: dict) -> tuple[dict, dict]:
    """Each seed's numbers under the plan and under the addendum, by seed: each reused from OUT/seed<N>.json and
    OUT/attractors/seed<N>.json (`measured_file`), else measured."""
    measured, added = {}, {}
    shown = not args.no_progress
    for path, run in progress(listed, len(listed), "seeds", shown, "seed"):
        stages = lambda: progress(None, len(STAGES), f"seed {run.seed}", shown, "stage")
        measured[run.seed] = common.measured_file(
            args.out / f"seed{run.seed}.json", plan["sha256"], key="plan_sha256", path=path,
            measure=lambda: measure_seed(run, plan, stages()), seed=run.seed, under="the plan",
            what=lambda n: f"{len(n['dense'])} dense, {len(n['base'])} base and {len(n['matched']['pairs'])} matched "
                           f"pairs")
        added[run.seed] = common.measured_file(
            args.out / "attractors" / f"seed{run.seed}.json", addendum["sha256"], key="addendum_sha256", path=path,
            measure=lambda: attractors.measure_seed(run, plan, addendum["measure"]), seed=run.seed,
            under="the addendum", what=lambda n: f"{len(n['pairs'])} base pairs' attractors")
    return measured, added


def decide_and_write(args, paths: list, plan: dict, addendum: dict, measured: dict, added: dict,
                     compared: list[dict]) -> dict:
    """Every claim decided on the measured seeds (`confirmatory.analyse`), written as OUT/results.json,
    OUT/table.md, OUT/per_seed.md, OUT/forest.png and, with --compare, OUT/comparison.md."""
    result = confirmatory.analyse(measured, plan, addendum, added)
    result.update(set=args.set, runs=[str(r) for r in paths], plan=str(args.plan), addendum=str(args.addendum))
    common.write_results(args.out, "results", result)
    write_atomic(args.out / "table.md", confirmatory.markdown_table(result) + "\n")
    write_atomic(args.out / "per_seed.md", confirmatory.per_seed_table(result) + "\n")
    common.write_figure(args.out, "forest", forest.draw(confirmatory.forest_rows(result),
                                                        f"the {args.set} seeds under the registered plan"))
    if compared:
        write_atomic(args.out / "comparison.md", confirmatory.comparison_table(result, *compared) + "\n")
    return result


def print_summary(args, result: dict, plan: dict) -> None:
    """Each claim's verdict (with its count and corrected p where it was tested), then where the results are."""
    for r in result["claims"]:
        tested = ("" if r["verdict"] == Word.NOT_TESTED else
                  f" ({r['k']} of {r['n']}, p = {confirmatory.fmt(r['p_corrected'])})")
        print(f"{r['section']} {r['name']}: {r['verdict']}{tested}")
    print(f"results in {args.out / 'results.json'} (plan {plan['sha256'][:12]})")

