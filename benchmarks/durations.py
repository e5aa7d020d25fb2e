"""How long the commands take, as a user sees it: the one source of every duration the pages and --help quote.

    python benchmarks/durations.py                       # every item but verify and suite (those kept)
    python benchmarks/durations.py --only verify,suite   # (re)time some items, keeping the others
    python benchmarks/durations.py --list                # the items and their commands

Runs each item's command as a fresh subprocess (bash, from the repository root or, for the items that need a
folder of their own, from the temporary one), start-up and compilation included, on committed inputs
(docs/runs/...), writing into a temporary folder, never into docs/. Writes tt_jax/data/benchmarks/durations.json: the
machine, and per item the command as a user types it (OUT: the temporary folder), its wall time in seconds, the
load average before it (what else was running: the machine's speed follows it) and any figures its output
gives (verify: each seed's time under the plan and under the addendum); the machine is the last call's, so time
every item on one machine. The evolve figures are not timed here: they come from tt_jax/data/benchmarks/
memory_exact.json and generation_*seeds.json (tt_jax/durations.py).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import tt_jax
from common import machine, result_path, write

tt_jax.reproducible()  # before machine() starts JAX: the instruction set it records is the commands'


ROOT = Path(__file__).resolve().parents[1]
ANALYSES = ("trails", "noise", "prediction", "virtual", "coupling", "classify", "evolution")


@dataclass
class Item:
    command: str          # as a user types it in the repository's root (in OUT where `in_out`); OUT: a fresh folder
    what: str
    prepare: Callable[[Path], None] = lambda out: None  # before the clock starts: copies, a short evolution
    parse: Callable[[str], dict] = lambda output: {}    # figures of its own in the command's output
    in_out: bool = False  # run in OUT (a study folder's paths are relative to the folder the command runs in)
    default: bool = True  # timed by a call without --only (verify and suite are long: asked for by name)
    must_pass: bool = True  # else a failure is recorded with its exit code (a suite's time is its time)


def copy_files(source: str, pattern: str, into: str = ""):
    """prepare: copies of the committed files ROOT/source/pattern into OUT/into, so that the command reuses them."""
    def prepare(out: Path) -> None:
        (out / into).mkdir(parents=True, exist_ok=True)
        for file in sorted((ROOT / source).glob(pattern)):
            shutil.copy(file, out / into / file.name)
    return prepare


def both(*steps):
    return lambda out: [step(out) for step in steps]


def link_scripts(out: Path) -> None:
    """prepare for an item run in OUT: `python scripts/NAME.py` there is this checkout's."""
    (out / "scripts").symlink_to(ROOT / "scripts")


def smoke_study(out: Path) -> None:
    """The smoke study unregistered in OUT/studies/smoke, as tests/test_studies.py registers it."""
    link_scripts(out)
    shutil.copytree(ROOT / "config" / "smoke_study", out / "studies" / "smoke")
    (out / "studies" / "smoke" / "plan.sha256").unlink(missing_ok=True)


def noise_study(out: Path) -> None:
    """The noise study in OUT/studies/noise with the committed exports but no results, so that a seed is measured."""
    link_scripts(out)
    study = out / "studies" / "noise"
    study.mkdir(parents=True)
    for name in ("study.yaml", "plan.json", "plan.sha256"):
        shutil.copy(ROOT / "studies" / "noise" / name, study / name)
    (study / "exports").symlink_to(ROOT / "studies" / "noise" / "exports")


def noise_measured(out: Path) -> None:
    """The noise study in OUT/studies/noise with its exports and its measured seeds (results/seed<N>.json), so that
    a look or the decision reads them and measures nothing."""
    noise_study(out)
    results = out / "studies" / "noise" / "results"
    results.mkdir()
    for file in sorted((ROOT / "studies" / "noise" / "results").glob("seed*.json")):
        shutil.copy(file, results / file.name)


def noise_rows(keep: tuple[str, ...]):
    """prepare: the noise study in OUT/studies/noise with only the rows `keep` in its plan (registered there) and
    seed 32's export carrying that plan's hash, so that study.py measures the seed for what those rows need."""
    def prepare(out: Path) -> None:
        from tt_jax.study.plan import digest

        link_scripts(out)
        study = out / "studies" / "noise"
        study.mkdir(parents=True)
        shutil.copy(ROOT / "studies" / "noise" / "study.yaml", study / "study.yaml")
        plan = json.loads((ROOT / "studies" / "noise" / "plan.json").read_text())
        plan["claims"] = [c for c in plan["claims"] if c["name"] in keep]
        plan["families"] = {c["family"]: "primary" for c in plan["claims"]}
        (study / "plan.json").write_text(json.dumps(plan, indent=1) + "\n")
        sha = digest(study / "plan.json")
        (study / "plan.sha256").write_text(sha + "\n")
        export = study / "exports" / "noise_0.05" / "seed32"
        shutil.copytree(ROOT / "studies" / "noise" / "exports" / "noise_0.05" / "seed32", export)
        manifest = json.loads((export / "run.json").read_text())
        (export / "run.json").write_text(json.dumps(dict(manifest, plan_sha256=sha), indent=1) + "\n")
    return prepare


def short_run(out: Path) -> None:
    """A 300-generation run to export (the committed runs are exports already)."""
    subprocess.run([sys.executable, str(ROOT / "scripts" / "evolve.py"), "--seed", "0", "--generations", "300",
                    "--out", str(out / "run"), "--no-progress"], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)


def sweep(out: Path) -> None:
    """A calibration sweep's folder (VARIANT/seed<N>) holding one 10,000-generation run: docs/runs/seed0."""
    (out / "sweep" / "default").mkdir(parents=True)
    (out / "sweep" / "default" / "seed0").symlink_to(ROOT / "docs" / "runs" / "seed0")


def per_seed(output: str) -> dict:
    """verify: each seed's time under the plan and under the addendum, as scripts/confirm.py prints them
    (tt_jax.study.common.measured_file: `seed N: measured ... under the plan in X s`)."""
    seeds: dict = {}
    for seed, under, seconds in re.findall(r"^seed (\d+): measured .* under the (plan|addendum) in (\d+) s$", output,
                                           re.MULTILINE):
        seeds.setdefault(seed, {})[under] = float(seconds)
    return dict(per_seed=seeds)


def summary(output: str) -> dict:
    """suite: pytest's last line (how many passed, failed and skipped)."""
    lines = output.strip().splitlines()
    return dict(summary=lines[-1].strip("= ") if lines else "")


def reused(output: str) -> dict:
    """decide, evidence: how many per-seed files the command reused (`seed N: reused FILE`), so that the figure
    is seen to be of the pooling alone."""
    return dict(reused_files=len(re.findall(r"^seed \d+: reused ", output, re.MULTILINE)))


# the exports of the structures analysis's studies (config/config.yaml: exploratory, one_population, same_genome)
RUNS_24 = " ".join(f"docs/runs/{study}seed{{0..7}}"
                   for study in ("", "structures/one_population/", "structures/same_genome/"))
PLAN = "--plan tt_jax/data/confirmatory_plan.json --addendum docs/results/confirmatory/addendum.json"

ITEMS = {
    **{name: Item(f"python scripts/{name}.py docs/runs/seed0 --out OUT", f"the {name} analysis at its defaults")
       for name in ANALYSES if name != "evolution"},
    "evolution": Item("python scripts/figures.py docs/runs/seed0 --out OUT --only evolution",
                      "the evolution analysis (no script of its own)"),
    "figures": Item("python scripts/figures.py docs/runs/seed0 --out OUT", "every analysis at its defaults"),
    "animate": Item("python scripts/animate.py docs/runs/seed0 --out OUT/animation.gif", "the last generation's game"),
    "attractors": Item("python scripts/attractors.py docs/runs/seed0 --generation 9999 --out OUT", "one pair"),
    "report": Item("python scripts/report.py docs/runs/seed0 --out OUT/report.html", "the report at its defaults"),
    "export": Item("python scripts/export.py OUT/run --out OUT/export", "a 300-generation run (evolved untimed)",
                   prepare=short_run),
    "pce_replay": Item("python scripts/pce_replay.py --out OUT/pce_replay.json", "the three published PCE runs"),
    "pce_ghost": Item("python scripts/pce_ghost.py --out OUT/pce_ghost.json", "the ghost study, published runs"),
    # the workflow's ghost study (config/config.yaml analyses: ghost; workflow/rules/analyses.smk)
    "ghost": Item("python scripts/pce_ghost.py --runs docs/runs/pce/seed{0..7} --shifts 0,5,20,75 --ghost 1 "
                  "--out OUT/ghost_seeds.json", "the ghost study on the 8 PCE exports"),
    "register": Item("python scripts/register.py studies/smoke --underpowered", "the smoke study (config/smoke_study)",
                     prepare=smoke_study, in_out=True),
    "structures": Item(f"python scripts/structures.py {RUNS_24} --out OUT", "the 24 runs of docs/results/structures"),
    # the committed per-seed files are reused where their `run` is the path given: docs/runs/seed<N>, from the root
    "evidence": Item("python scripts/evidence.py docs/runs/seed{0..7} --out OUT",
                     "the 8 exploratory seeds, reusing the committed per-seed files",
                     prepare=copy_files("docs/results/evidence", "seed*.json"), parse=reused),
    "evidence_one_seed": Item("python scripts/evidence.py docs/runs/seed0 --out OUT", "one seed measured"),
    # the workflow's decide_exploratory (workflow/rules/confirm.smk), on copies of the seed set's measured files
    "decide": Item(f"python scripts/confirm.py docs/runs/seed{{0..7}} --set exploratory --out OUT {PLAN}",
                   "the exploratory set, every seed measured already",
                   prepare=both(copy_files("docs/results/confirmatory/exploratory", "seed*.json"),
                                copy_files("docs/results/confirmatory/exploratory/attractors", "seed*.json",
                                           "attractors")), parse=reused),
    "reference_figures": Item("python scripts/figures.py docs/runs/seed5 --out OUT --only evolution",
                              "the reference seed's fitness figure"),
    "diversity": Item("python scripts/diversity.py docs/runs/seed0 docs/runs/seed1 --out OUT", "two runs"),
    "targets": Item("python scripts/targets.py docs/runs/seed0 docs/runs/seed1 --out OUT", "two runs"),
    "sweep_windows": Item("python scripts/sweep_windows.py OUT/sweep --out OUT/windows",
                          "a sweep of one 10,000-generation run (docs/runs/seed0)", prepare=sweep),
    "study": Item("python scripts/study.py studies/noise --seeds 32 --measure-only",
                  "one seed of the noise study measured (a copy of studies/noise without its results)",
                  prepare=noise_study, in_out=True),
    # a seed measured for only what a plan's rows need (study_power.needs): the dense replays, or nothing replayed
    "study_dense": Item("python scripts/study.py studies/noise --seeds 32 --measure-only",
                        "one seed of the noise study measured for a regular_fraction row alone (the dense replays)",
                        prepare=noise_rows(("regular_fraction_0.2_vs_0.05",)), in_out=True),
    "study_history": Item("python scripts/study.py studies/noise --seeds 32 --measure-only",
                          "one seed of the noise study measured for an established_generation row alone (no replay)",
                          prepare=noise_rows(("established_0.2_vs_0.05",)), in_out=True),
    # the start-up of a study's workflow jobs (tt_jax.study.schedule): a process that imports, compiles and writes
    "job_evolve": Item("tt-jax evolve --seed 0 --generations 1 --out OUT/run --no-progress",
                       "an evolve job's start-up: a one-generation run (imports, compilation, the archive)"),
    "job_look": Item("tt-jax study studies/noise --look 1 --no-progress",
                     "a look's decision: the noise study's 16 measured seeds read, decided and written",
                     prepare=noise_measured, in_out=True),
    "job_decide": Item("tt-jax study studies/noise --no-progress",
                       "a study's decision: the noise study's 16 measured seeds decided, tables, forest plot and page",
                       prepare=noise_measured, in_out=True),
    # the README's verify command, every seed measured from nothing: about an hour
    "verify": Item("python scripts/confirm.py docs/runs/seed{8..31} --set confirmatory --out OUT",
                   "the 24 confirmatory seeds measured and decided", parse=per_seed, default=False),
    "suite": Item("pytest", "the whole test suite", parse=summary, default=False, must_pass=False),
    # the README's test command as a new user runs it: a fresh clone of HEAD, its own venv, the install, pytest
    "suite_venv": Item("git clone -q ROOT OUT/clone && cd OUT/clone && python3 -m venv .venv && . .venv/bin/activate "
                       "&& pip install -q -e '.[test]' -c constraints.txt && pytest",
                       "the README's test command in a fresh clone and venv, the install included", parse=summary,
                       default=False, must_pass=False),
}


def time_item(name: str) -> dict:
    item = ITEMS[name]
    load = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        item.prepare(out)
        command = re.sub(r"\bOUT\b", tmp, item.command).replace("ROOT", str(ROOT))
        # bash, as a user's shell: the braces expand; `python` and `pytest` are this interpreter's; no compilation
        # cache, which a fresh machine does not have
        env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
        env.pop("JAX_COMPILATION_CACHE_DIR", None)
        start = time.perf_counter()
        done = subprocess.run(["bash", "-c", command], cwd=out if item.in_out else ROOT, env=env,
                              capture_output=True, text=True)  # stdout apart: the progress bars are on stderr
        seconds = time.perf_counter() - start
    if done.returncode != 0:
        failed = (f"{name}: `{item.command}` failed (exit code {done.returncode}):\n"
                  f"{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
        if item.must_pass:
            sys.exit(failed)
        print(failed, file=sys.stderr)
    return dict(command=item.command, what=item.what, seconds=round(seconds, 1), load_average_1min=load,
                **({} if done.returncode == 0 else dict(exit_code=done.returncode)), **item.parse(done.stdout))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", default=None, help="comma-separated items to (re)time, merged into the existing JSON")
    p.add_argument("--list", action="store_true", help="print the items and their commands")
    args = p.parse_args()
    if args.list:
        for name, item in ITEMS.items():
            print(f"{name:18} {item.command}{'' if item.default else '   (only by name)'}")
        return
    names = args.only.split(",") if args.only else [n for n, item in ITEMS.items() if item.default]
    unknown = [n for n in names if n not in ITEMS]
    if unknown:
        sys.exit(f"--only: no item {unknown[0]!r}; see --list")
    path = result_path("durations", "json")
    # merged into what the file holds: a call without --only keeps the long items timed by name
    kept = json.loads(path.read_text())["items"] if path.exists() else {}
    where = machine()
    items = dict(kept)
    for name in names:
        items[name] = time_item(name)
        print(f"{name}: {items[name]['seconds']} s  ({items[name]['command']})", flush=True)
        # written after each item: a long call interrupted keeps what it measured
        write("durations", dict(benchmark="durations", machine=where,
                                items={n: items[n] for n in ITEMS if n in items}))


if __name__ == "__main__":
    main()
