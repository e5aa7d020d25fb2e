"""`tt-jax new-study studies/NAME ...`: write a complete, valid study folder from one command (docs/studies.md).

The design is given once, here: the arms (a name, seeds, and overrides or a config file), the generations, the
rows (paper claims on an arm, comparisons of a measure between two arms) and, optionally, sequential looks.
Writes study.yaml (the arms, seeds, generations), plan.json (the rows and every other field at its documented
default for that many generations; no arms, seeds or generations: the plan takes them from study.yaml and its
hash covers both) and a preregistration.md skeleton to fill in. Nothing is registered: read the files, fill in
the preregistration, then run tt-jax register."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import guarded, Parser, positive_int
from tt_jax import tasks
from tt_jax.config import ConfigError
from tt_jax.run.files import write_atomic
from tt_jax.study import design, flow, plugs, sequential

SIDES = {"above": 1, "below": -1}


def parser() -> Parser:
    p = Parser(prog="tt-jax new-study", writes="STUDY/study.yaml, STUDY/plan.json, STUDY/preregistration.md (a new "
                                          "folder; nothing already there is overwritten)",
               takes=durations.takes("register", "(it validates the study as tt-jax register does)"),
               description="Write a new study folder from its design: arms, generations, rows, looks "
                           "(docs/studies.md). Then fill in preregistration.md and run tt-jax register.")
    p.add_argument("study", type=Path, help="the new study's folder, as the workflow will see it (studies/NAME)")
    p.add_argument("--generations", type=positive_int, required=True, help="generations each seed is evolved")
    p.add_argument("--arm", nargs="+", action="append", required=True, metavar="NAME SEEDS [CONFIG]",
                   help="an arm: its name, its seeds (56-71 or 56,58), and its config: a JSON mapping of overrides "
                        "(e.g. '{\"game\": {\"sensor_noise\": 0.2}}') or a config file's path; left out: the "
                        "default config. Give --arm once an arm")
    p.add_argument("--paper", nargs=2, action="append", default=[], metavar=("CLAIM", "ARM"),
                   help="a paper-claim row: a claim of the registered catalog decided on one arm's seeds")
    p.add_argument("--compare", nargs=5, action="append", default=[], metavar=("MEASURE", "X", "SIDE", "Y", "BAND"),
                   help="a comparison row: MEASURE of arm X above|below arm Y, with its negligible band (> 0, in the "
                        "measure's units), e.g. regular_fraction noise_0.2 above noise_0.05 0.1")
    p.add_argument("--hypothesis", nargs=2, action="append", default=[], metavar=("ROW", "WHY"),
                   help="why a comparison row's X should lie on its side of Y (the row is MEASURE_X_vs_Y); a row "
                        "left without one gets a placeholder to replace in plan.json, which tt-jax register refuses")
    p.add_argument("--looks", default=None, metavar="N,N,...",
                   help="sequential looks, seeds an arm (e.g. 16,32,48; the last is every seed an arm lists)")
    p.add_argument("--spending", default="obrien-fleming", choices=sequential.SPENDING,
                   help="how alpha is split over the looks (docs/studies.md); default obrien-fleming")
    p.add_argument("--group-size", type=positive_int, default=4, help="seeds of an arm in one evolve job (4)")
    p.add_argument("--runs", default=None, help="where the run folders go (default checkpoints/studies/NAME)")
    p.add_argument("--title", default=None, help="the plan's title (default: the folder's name)")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax new-study")
def command(args) -> int:
    folder = args.study
    written = [folder / design.STUDY_FILE, folder / design.PLAN_FILE, folder / "preregistration.md"]
    there = [f for f in written if f.exists()]
    if there:
        raise ConfigError(f"{there[0]} exists; tt-jax new-study writes a new study and overwrites nothing: choose "
                          f"another folder, or edit the files there")
    arms = {}
    for spec in args.arm:
        if len(spec) not in (2, 3):
            raise ConfigError(f"--arm {' '.join(spec)}: give NAME SEEDS [CONFIG]")
        arms[spec[0]] = dict(seeds=spec[1], **({"config": config_of(spec[2], spec[0])} if len(spec) == 3 else {}))
    # the model's plug (its catalogs and plan template), by the task the arms' configs name
    plug = plugs.of(tasks.study_plug(design.task_of({a: spec.get("config", {}) for a, spec in arms.items()},
                                                   folder)))
    rows, families = [], {}
    for measure, x, side, y, band in args.compare:
        if side not in SIDES:
            raise ConfigError(f"--compare {measure} {x} {side} {y}: the side is 'above' or 'below', got {side!r}")
        try:
            band = float(band)
        except ValueError:
            raise ConfigError(f"--compare {measure}: the band must be a number > 0, got {band!r}") from None
        families["comparisons"] = "primary"
        rows.append(dict(name=f"{measure.replace('claim:', '')}_{x}_vs_{y}", kind="comparison",
                         family="comparisons", measure=measure, arms=[x, y], direction=SIDES[side], band=band,
                         hypothesis=plug.HYPOTHESIS_PLACEHOLDER))
    why = dict(args.hypothesis)
    unknown = sorted(set(why) - {r["name"] for r in rows})
    if unknown:
        raise ConfigError(f"--hypothesis {unknown[0]}: no comparison row of that name; the rows are "
                          f"{', '.join(r['name'] for r in rows) or 'none'} (MEASURE_X_vs_Y)")
    for r in rows:
        r["hypothesis"] = why.get(r["name"], r["hypothesis"])
    for claim, arm in args.paper:
        families["paper"] = "primary"
        rows.append(dict(name=f"{claim}_{arm}", kind="paper", family="paper", claim=claim, arm=arm))
    if not rows:
        raise ConfigError("a study needs at least one row: --compare or --paper")
    seq = None
    if args.looks is not None:
        try:
            looks = [int(n) for n in args.looks.split(",")]
        except ValueError:
            raise ConfigError(f"--looks: seeds an arm, like 16,32,48, got {args.looks!r}") from None
        seq = dict(looks=looks, spending=args.spending)
    study_yaml = study_text(folder, args.generations, args.group_size, arms, args.runs,
                            export_options=plug.export_options(args.generations))
    plan = plug.plan_template(args.title or f"The study {folder.name}", args.generations, families, rows, seq,
                              document=str(folder / "preregistration.md"))
    # checked as register.py checks it, before anything is written
    folder.mkdir(parents=True, exist_ok=True)
    try:
        write_atomic(folder / design.STUDY_FILE, study_yaml)
        write_atomic(folder / design.PLAN_FILE, json.dumps(plan, indent=1) + "\n")
        study = design.load(folder)
        flow.check(study, flow.with_design(study, plan), plug)
    except ConfigError:
        for f in written[:2]:
            f.unlink(missing_ok=True)
        raise
    write_atomic(folder / "preregistration.md", preregistration(study, plan, placeholder=plug.HYPOTHESIS_PLACEHOLDER))
    print(f"wrote {', '.join(str(f) for f in written)}. Fill in preregistration.md, then: "
          f"tt-jax register {folder} --pilot PILOT (or --assume ...)")
    return 0


def config_of(text: str, arm: str):
    """An arm's config on the command line: a JSON mapping, or a config file's path."""
    if text.lstrip().startswith("{"):
        try:
            value = json.loads(text)
        except ValueError as err:
            raise ConfigError(f"--arm {arm}: the config is not a JSON mapping: {err}") from None
        return value
    return text


def study_text(folder: Path, generations: int, group_size: int, arms: dict, runs: str | None = None, *,
               export_options: str) -> str:
    lines = ["# written by tt-jax new-study; the plan (plan.json) takes the arms, seeds and generations from "
             "here,", "# and its registered hash covers both files (docs/studies.md)",
             f"study: {folder}", f"generations: {generations}", f"group_size: {group_size}",
             f"export_options: \"{export_options}\"   # keeps every generation the "
             f"plan samples"] + ([f"runs: {runs}"] if runs else []) + ["arms:"]
    for name, spec in arms.items():
        lines.append(f"  {name}:")
        if "config" in spec:
            lines.append(f"    config: {json.dumps(spec['config'])}")
        lines.append(f"    seeds: \"{spec['seeds']}\"")
    return "\n".join(lines) + "\n"


def why(row: dict, placeholder: str) -> str:
    """A comparison's reason as the preregistration states it: its hypothesis, or where to write it."""
    if row["hypothesis"] == placeholder:
        return "(fill in, here and in plan.json's 'hypothesis')"
    return row["hypothesis"]


def preregistration(study: design.Study, plan: dict, *, placeholder: str) -> str:
    arms = "\n".join(f"- **{a.name}**: seeds {design.span(a.seeds)}, config "
                     f"{json.dumps(a.config) if a.config else 'the default'}" for a in study.arms)
    said = lambda r: (f"`{r['measure']}` of {r['arms'][0]} {'above' if r['direction'] > 0 else 'below'} "
                      f"{r['arms'][1]}, band ±{r['band']:g}. Why: {why(r, placeholder)}" if r["kind"] == "comparison"
                      else f"paper claim `{r['claim']}` on arm {r['arm']}")
    rows = "\n".join(f"- `{r['name']}`: " + said(r) for r in plan["claims"])
    looks = plan.get("sequential")
    looks_text = (f"Sequential: looks at {', '.join(map(str, looks['looks']))} seeds an arm, alpha spent by "
                  f"{looks['spending']} (docs/studies.md)." if looks else "One look, at every seed.")
    return f"""# {plan['title']}: preregistration

Written and committed, with `plan.sha256`, before the first run of any of its seeds. The design is
`study.yaml`, the hypotheses `plan.json`; where this page and those files differ, the files decide.

## The question

(fill in: what is asked, and why the paper or an earlier study leads to it)

## Design

{arms}

{study.generations} generations a seed. {looks_text}

## Hypotheses

{rows}

## Sample size

(paste the table `tt-jax register {study.folder} --pilot PILOT` or `--assume ...` prints: n_min, the
seeds an arm for 80 % power, the predicted time; say where the pilot's effect came from and what margin you took)

## Deviations from the plan

None yet. Any will be recorded here, with the reason, before the results are read.
"""
