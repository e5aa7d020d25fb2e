"""Peak memory (RSS) of an evolution run at the paper's settings.

    python benchmarks/memory.py [--generations 5] [--integrator exact|rk4]

Runs scripts/evolve.py in a child process into a temporary folder and reads the child's peak resident set
size from the operating system (getrusage of the children). Writes tt_jax/data/benchmarks/memory_<integrator>.json,
with the machine and its load average before the run.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine, write

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--generations", type=int, default=5)
    p.add_argument("--integrator", choices=("rk4", "exact"), default="exact")
    args = p.parse_args()
    where = machine()  # before the run: its load average is what else was running
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        subprocess.run([sys.executable, str(ROOT / "scripts" / "evolve.py"), "--out", f"{tmp}/run", "--no-progress",
                        "--generations", str(args.generations), "--integrator", args.integrator], check=True)
        wall = time.perf_counter() - start
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    print(f"evolution at the paper's settings ({args.integrator}, {args.generations} generations): "
          f"peak RSS {peak_mb:.0f} MB, {wall:.1f} s in all")
    write(f"memory_{args.integrator}", dict(benchmark="memory", machine=where, integrator=args.integrator,
                                            generations=args.generations, peak_rss_mb=peak_mb, wall_s=wall))


if __name__ == "__main__":
    main()
