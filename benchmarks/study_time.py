"""A study's predicted wall time beside its measured one: registration's prediction (`tt-jax register
--power-json`, job by job from tt_jax/data/benchmarks/durations.json) and `tt-jax study run -c CORES` timed
end to end, in a fresh folder, for each study below. Time durations.py's items first, in the same hour: only
figures of one machine and one load compare.

    python benchmarks/durations.py --only job_evolve,job_look,job_decide,export,study_dense
    python benchmarks/study_time.py                    # both studies; writes tt_jax/data/benchmarks/study_time.json

The studies: the smoke study (config/smoke_study: 2 arms x 3 seeds x 60 generations, two looks), and a real-sized
one look (2 arms x 4 seeds x 1,000 generations, one regular_fraction row, as `tt-jax new-study` writes it).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import tt_jax
from common import machine, write

tt_jax.reproducible()

ROOT = Path(__file__).resolve().parents[1]
TT = [sys.executable, "-m", "tt_jax"]


def smoke(folder: Path) -> list[str]:
    shutil.copytree(ROOT / "config" / "smoke_study", folder / "studies" / "smoke")
    return ["studies/smoke"]


def real_look(folder: Path) -> list[str]:
    run(folder, "new-study", "studies/timing", "--generations", "1000", "--arm", "low", "500-503",
        '{"game": {"sensor_noise": 0.05}}', "--arm", "high", "504-507", '{"game": {"sensor_noise": 0.2}}',
        "--compare", "regular_fraction", "high", "above", "low", "0.1", "--hypothesis",
        "regular_fraction_high_vs_low", "a timing check of the workflow, not a result")
    return ["studies/timing"]


STUDIES = {"smoke": smoke, "real_look": real_look}


def run(folder: Path, *argv: str) -> str:
    done = subprocess.run([*TT, *argv], cwd=folder, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(argv)} failed:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    return done.stdout


def measure(name: str, cores: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        study, = STUDIES[name](folder)
        run(folder, "register", study, "--underpowered", "--no-power", "a timing check", "--cores", str(cores),
            "--power-json", "power.json")
        predicted = json.loads((folder / "power.json").read_text())["time"]
        load = os.getloadavg()[0]
        start = time.perf_counter()
        run(folder, "study", "run", study, "-c", str(cores), "--", "--config", "run_uncommitted=true")
        wall = time.perf_counter() - start
    return dict(study=study, cores=cores, predicted_s=predicted["here_max"], measured_s=round(wall, 1),
                ratio=round(predicted["here_max"] / wall, 3), jobs=predicted["jobs"], load_average_1min=load)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--only", default=",".join(STUDIES), help=f"comma-separated studies ({', '.join(STUDIES)})")
    p.add_argument("--cores", type=int, default=os.cpu_count() or 1)
    args = p.parse_args()
    where = machine()
    results = {}
    for name in args.only.split(","):
        results[name] = measure(name, args.cores)
        r = results[name]
        print(f"{name}: predicted {r['predicted_s']:.0f} s, measured {r['measured_s']:.0f} s (ratio {r['ratio']:.2f}, "
              f"load {r['load_average_1min']:.1f})", flush=True)
    write("study_time", dict(benchmark="study_time", machine=where, results=results))


if __name__ == "__main__":
    main()
