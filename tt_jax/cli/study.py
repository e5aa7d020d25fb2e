"""`tt-jax study studies/NAME`: measure a registered study's seeds and decide its claims (docs/studies.md).

Writes RESULTS/seed<N>.json per seed (kept and reused under the same plan, so a long measurement resumes seed by
seed), and, unless --measure-only, RESULTS/results.json (every claim: per-seed values, the decision rule's numbers,
the verdict, the plan's SHA-256), RESULTS/table.md, RESULTS/per_seed.md and RESULTS/forest.png. RESULTS is the
study's `results` folder (study.yaml)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import add_progress, guarded, Parser, positive_int, progress, seed_list
from tt_jax.config import ConfigError
from tt_jax.run.archive import ArchiveError, open_run, write_atomic
from tt_jax.run.files import read_manifest
from tt_jax.study import common, design, flow, forest, page, readings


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
    from tt_jax.cli import study_status

    argv = sys.argv[1:] if argv is None else argv
    if study_status.wanted(argv):  # read from files alone (tt_jax.cli.main gets here without setting up JAX)
        return study_status.main(argv)
    return command(parser().parse_args(argv))


@guarded("tt-jax study")
def command(args) -> int:
    study = design.load(args.study)
    plug = design.plug(study)  # the model's measures, claims, tables and page
    plan = flow.load_plan(study, plug)
    if args.readings:
        return write_readings(study, args)
    if args.above is not None or args.undefined_as is not None:
        raise ConfigError("--above and --undefined-as go with --readings")
    seeds = args.seeds if args.seeds is not None else measurable(study, plan)
    unknown = sorted(set(seeds) - set(study.seeds))
    if unknown:
        raise ConfigError(f"--seeds: {unknown} are no seeds of {study.folder} ({design.span(study.seeds)})")
    if args.seeds is not None and not args.measure_only:
        raise ConfigError("--seeds goes with --measure-only: the claims are decided on every seed of the study")
    out = Path(study.results)
    runs = {s: checked_run(study, plan, s) for s in seeds}
    level = plug.needs(plan)
    shown = not args.no_progress
    measured = {}
    for seed, (path, run) in progress(list(runs.items()), len(runs), "seeds", shown, "seed"):
        stages = lambda: progress(None, len(plug.LEVELS[level]), f"seed {seed}", shown, "stage")
        measured[seed] = common.measured_file(
            out / f"seed{seed}.json", plan["sha256"], key="plan_sha256", path=path,
            measure=lambda: plug.measure(run, plan, stages()), seed=seed, under="the plan",
            what=plug.describe)
    if args.measure_only:
        return 0
    if args.look is not None:
        return write_look(study, plan, measured, args.look, out, plug=plug)
    result = flow.analyse(study, plan, measured, plug=plug)
    common.write_results(out, "results", result)
    write_atomic(out / "table.md", flow.markdown_table(result) + "\n")
    write_atomic(out / "per_seed.md", flow.per_seed_table(result) + "\n")
    forest_png = common.write_figure(out, "forest", forest.draw(flow.forest_rows(result), f"study {study.name}",
                                                                groups=list(result["arms"])))
    histories = {s: runs[s][1].history() for seeds in result["arms"].values() for s in seeds}
    write_atomic(out / "index.html", page.page(study, plan, result, forest_png, histories, out,
                                                     plug=plug))
    for r in result["claims"]:
        print(f"{r['family']} {r['name']}: {r['verdict']} ({r['summary_of']} {r['summary']:.3g}, "
              f"p = {r['p_corrected']:.2g})")
    print(f"{result['status']}; results in {out / 'results.json'} and {out / 'index.html'} (plan "
          f"{plan['sha256'][:12]})")
    return 0


def write_readings(study: design.Study, args) -> int:
    """RESULTS/readings.json from the decided RESULTS/results.json (`tt_jax.study.readings`)."""
    decided = Path(study.results) / "results.json"
    if not decided.is_file():
        raise ConfigError(f"{decided} does not exist: decide the study first (tt-jax study {study.folder})")
    result = json.loads(decided.read_text())
    numbers = dict(readings.study(result, above=args.above, undefined_as=args.undefined_as),
                   command=f"tt-jax study {study.folder} --readings"
                   + (f" --above {args.above:g}" if args.above is not None else "")
                   + (f" --undefined-as {args.undefined_as:g}" if args.undefined_as is not None else ""))
    common.write_results(Path(study.results), "readings", numbers)
    for r in numbers["rows"]:
        d = r["difference_of_means"]
        p = "undefined" if r["undefined_p"] is None else f"{r['undefined_p']:.2g}"
        print(f"{r['name']} ({r['verdict']}, {r['look_seeds']} seeds an arm): undefined {r['undefined']} "
              f"(Fisher p {p})" + ("" if d is None else f"; difference of means {d['difference']:+.3f} "
                                                       f"{[round(v, 3) for v in d['interval']]}"))
    print(f"readings in {Path(study.results) / 'readings.json'} (exploratory: no verdict)")
    return 0


def measurable(study: design.Study, plan: dict) -> list[int]:
    """The seeds a decision reads: every seed of a plan without looks; of a sequential plan, the first look's
    and those of every later look whose exports all exist (the workflow exports a look only when it is needed)."""
    seq = design.looks(study, plan)
    if seq["spending"] is None:
        return study.seeds
    seeds = []
    for n in seq["looks"]:
        look = [s for a in study.arms for s in a.seeds[:n]]
        if seeds and not all(Path(study.export_dir(study.arm_of(s).name, s)).exists() for s in look):
            break
        seeds = look
    return seeds


def write_look(study: design.Study, plan: dict, measured: dict, look: int, out: Path, *, plug) -> int:
    """RESULTS/looks/look<K>.json: the looks up to K decided, and whether the study stops at or before K."""
    seq = design.looks(study, plan)
    if look > len(seq["looks"]):
        raise ConfigError(f"--look {look}: the plan has {len(seq['looks'])} looks")
    n = seq["looks"][look - 1]
    upto = {s: v for s, v in measured.items() if any(s in a.seeds[:n] for a in study.arms)}
    result = flow.analyse(study, plan, upto, plug=plug)
    reached = result["looks"][-1]["look"]
    if reached < look and not result["stop"]:
        raise ConfigError(f"look {look} needs {n} seeds an arm measured; only look {reached}'s are")
    record = dict(plan_sha256=plan["sha256"], look=look, seeds=n, stop=bool(result["stop"]), looks=result["looks"],
                  status=result["status"], rows=[look_numbers(r) for r in result["claims"]])
    common.write_results(out / "looks", f"look{look}", record)
    print(f"look {look} ({n} seeds an arm): " + ("the study stops" if record["stop"] else
                                                   f"undecided rows remain: look {look + 1} is needed"))
    return 0


def look_numbers(row: dict) -> dict:
    """A row's numbers as a look decided them: the word, the look, the summary with its interval, the p values,
    and each arm's defined seeds and median (a comparison) or the k of n (a paper claim)."""
    import numpy as np

    out = {k: row[k] for k in ("name", "verdict", "decided_at_look", "look_seeds", "alpha", "summary_of", "summary",
                               "interval", "p", "p_corrected", "n_min", "reason")}
    out.update({k: row[k] for k in ("interval_confidence", "interval_method", "registered_verdict",
                                    "registered_interval", "registered_interval_confidence",
                                    "registered_interval_method") if k in row})  # a rule not the registered plans'

    if row["kind"] == "comparison":
        out["arms"] = {arm: dict(seeds=len(v), defined=len(d := [x for x in v.values() if x is not None]),
                                 median=float(np.median(d)) if d else None) for arm, v in row["per_arm"].items()}
    else:
        out.update(k=row["k"], n=row["n"])
    return out


def checked_run(study: design.Study, plan: dict, seed: int):
    """(path, run) of a seed's export, after checking it was evolved under the registered plan to the end."""
    arm = study.arm_of(seed)
    path = Path(study.export_dir(arm.name, seed))
    if not path.exists():
        raise ArchiveError(f"seed {seed} of arm {arm.name!r} has no export at {path}; evolve and export it first "
                           f"(tt-jax study run {study.folder})")
    run = open_run(path)
    manifest = read_manifest(path)
    if manifest.get("plan_sha256") != plan["sha256"]:
        raise ConfigError(f"{path}: the run does not carry the registered plan's hash ({plan['sha256'][:12]}...; it "
                          f"records {str(manifest.get('plan_sha256'))[:12]}...): it was not evolved under the plan, "
                          f"so it cannot be decided by it")
    if int(run.generations[-1]) != study.generations - 1:
        raise ArchiveError(f"{path} ends at generation {int(run.generations[-1])}; the plan reads runs of "
                           f"{study.generations} generations (resume it)")
    return path, run
