"""The engine against the hand-vectorised C bound, before and after: ../shared/perf/exact_limit.sh run alternately
on a revision before (--before REV, checked out in a temporary worktree) and on HEAD, --runs times each, parsed
into tt_jax/data/benchmarks/exact_limit.json (each run's figures and load, and the medians of both).

    python benchmarks/exact_limit_runs.py --before 53c8398 --runs 3 [--name exact_limit]

The script reads the engine's figure where the benchmarks write it now (tt_jax/data/benchmarks/); the shared
script still names the folder they wrote to before (benchmarks/results/), so a copy of it with that one path
changed is what runs. Only figures of one call compare: the machine is shared.
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from common import ROOT, checked_out, machine, write

SHARED = ROOT.parent / "shared" / "perf"
FIGURES = re.compile(r"game_ref ([\d.]+) s/gen; game_vec_limit ([\d.]+) \(1 thread\), ([\d.]+) \(2 threads\); "
                     r"engine ([\d.]+) s/gen")
LOAD = re.compile(r"load before: ([\d.]+)")


def one_run(script: Path, tree: Path) -> dict:
    done = subprocess.run(["bash", str(script), sys.executable], cwd=tree, capture_output=True, text=True)
    found, load = FIGURES.search(done.stdout), LOAD.search(done.stdout)
    if done.returncode != 0 or found is None:
        sys.exit(f"exact_limit.sh failed in {tree}:\n{done.stdout[-1500:]}\n{done.stderr[-1500:]}")
    ref, vec1, vec2, engine = map(float, found.groups())
    return dict(game_ref_s=ref, bound_1_thread_s=vec1, bound_2_threads_s=vec2, engine_s=engine,
                bound_faster_2_threads=round(engine / vec2, 3), load_average_1min=float(load.group(1)))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--before", required=True, help="the revision before the change (a commit)")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--name", default="exact_limit", help="the record's name: tt_jax/data/benchmarks/NAME.json")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for name in ("exact_limit.sh", "game_ref.c", "game_vec_limit.c"):
            shutil.copy(SHARED / name, tmp / name)
        script = tmp / "exact_limit.sh"
        script.write_text(script.read_text().replace("{T}/c/benchmarks/results/", "{T}/c/tt_jax/data/benchmarks/"))
        with checked_out(args.before) as before:
            runs = {"before": [], "after": []}
            for r in range(args.runs):
                for which, tree in (("before", before), ("after", ROOT)):
                    runs[which].append(one_run(script, tree))
                    print(f"{which} run {r + 1}: the bound is {runs[which][-1]['bound_faster_2_threads']:.2f}x "
                          f"faster (load {runs[which][-1]['load_average_1min']:.2f})", flush=True)
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout
    medians = {k: statistics.median(r["bound_faster_2_threads"] for r in v) for k, v in runs.items()}
    print(f"median over {args.runs} runs: before {medians['before']:.2f}x, after {medians['after']:.2f}x")
    write(args.name, dict(benchmark="exact_limit", machine=machine(), before=args.before, after=head.strip(),
                              runs=runs, median_bound_faster_2_threads=medians))


if __name__ == "__main__":
    main()
