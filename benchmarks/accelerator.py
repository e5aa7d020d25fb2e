"""The engine on a GPU against the same machine's CPU, in one call (docs/performance.md, "On a GPU").

    python benchmarks/accelerator.py            # where a GPU is lent: everything below, a few minutes
    python benchmarks/accelerator.py --quick    # the same path in miniature (a CI check of the script, on any CPU)

Without a GPU (and without --quick) it says so in one line and measures nothing. With one, each figure comes from a
fresh process on the GPU and again on the machine's own CPU cores (JAX_PLATFORMS=cpu), at the paper's settings:

- one run's exact-integrator generation (the median of 5 after compilation);
- 4, 64 and 256 seeds in one program, per seed-generation, with the peak device memory;
- the RK4 path (1 and 4 seeds);
- one seed's confirmatory measurement (`measure_seed` of the committed export docs/runs/seed8 under the
  registered plan), end to end and per stage;
- bit for bit: the GPU's measurement of that seed against the CPU's committed one
  (docs/results/confirmatory/seed8.json) and against this machine's CPU: the dense best pairs' switch counts and
  turn-taking flags, the labels, the base pairs' switches, and the whole file.

Writes tt_jax/data/benchmarks/accelerator_<device>.json naming the device (--out another path; --quick writes to a
temporary folder unless --out is given).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
HERE = Path(__file__).resolve().parent
EXPORT, COMMITTED = ROOT / "docs" / "runs" / "seed8", ROOT / "docs" / "results" / "confirmatory" / "seed8.json"
PAPER = dict(generation_repeats=5, seeds=(4, 64, 256), rk4_seeds=(1, 4), rk4_repeats=3, batch_repeats=3)
QUICK = dict(generation_repeats=2, seeds=(2,), rk4_seeds=(1,), rk4_repeats=1, batch_repeats=1, population=4)


def child(platform: str, *argv) -> dict:
    """One measurement in a fresh process on `platform` ("gpu" or "cpu"): its last stdout line, as JSON."""
    env = dict(os.environ, JAX_PLATFORMS="cuda" if platform == "gpu" else "cpu")
    r = subprocess.run([sys.executable, str(Path(__file__)), "--child", *map(str, argv)], env=env, cwd=ROOT,
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"accelerator.py: the {platform} measurement {' '.join(map(str, argv))} failed: "
                 f"{(r.stderr.strip().splitlines() or ['no output'])[-1]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


# --- in the child ---------------------------------------------------------------------------------------------

def generation(integrator: str, seeds: int, repeats: int, population: int) -> dict:
    import jax

    sys.path.insert(0, str(HERE))
    from generation import measure

    out = measure(integrator, population, seeds, repeats)
    stats = jax.devices()[0].memory_stats() or {}  # None on the CPU
    out["peak_device_bytes"] = stats.get("peak_bytes_in_use")
    return out


class StageTimes:
    """The `bar` measure_seed reports its stages to: the seconds of each stage."""

    def __init__(self):
        self.times, self._name, self._start = {}, None, None

    def set_postfix_str(self, name):
        self._name, self._start = name, time.perf_counter()

    def update(self):
        self.times[self._name] = time.perf_counter() - self._start

    def close(self):
        pass


def measurement(export: str, plan: str, out: str) -> dict:
    from tt_jax.run.archive import open_run
    from tt_jax.study.common import to_jsonable
    from tt_jax.turn_taking.study import confirmatory
    from tt_jax.turn_taking.study.confirmatory_measure import measure_seed

    start = time.perf_counter()
    run = open_run(export)
    stages = StageTimes()
    numbers = to_jsonable(measure_seed(run, confirmatory.load_plan(Path(plan)), stages))
    total = time.perf_counter() - start
    Path(out).write_text(json.dumps(numbers))
    return dict(seconds=total, stages=stages.times)


# --- comparing two measurements of one seed -------------------------------------------------------------------

def agreement(mine: dict, theirs: dict, plan: dict) -> dict:
    """What of two measurements of one seed is equal: per dense pair the original replay's switch count and
    turn-taking flag, the label at the primary threshold, per base pair its switches; and the whole file."""
    from tt_jax.turn_taking.analysis import targets
    from tt_jax.turn_taking.study.confirmatory_measure import labels_at

    gens = sorted(set(mine["dense"]) & set(theirs["dense"]), key=int)
    takes = lambda d, g: bool(targets.takes_turns(d["dense"][g]["switches"][0], d["dense"][g]["share"][0]))
    primary = plan["labels"]["primary_threshold"]
    la, lb = labels_at(mine["dense"], primary, plan), labels_at(theirs["dense"], primary, plan)
    base = list(zip(mine["base"], theirs["base"]))
    return dict(
        dense_pairs=len(gens),
        switches_equal=sum(mine["dense"][g]["switches"][0] == theirs["dense"][g]["switches"][0] for g in gens),
        turn_taking_equal=sum(takes(mine, g) == takes(theirs, g) for g in gens),
        labels_equal=sum(la[k] == lb[k] for k in la if k in lb),
        base_pairs=len(base), base_switches_equal=sum(x["switches"] == y["switches"] for x, y in base),
        whole_file_equal=mine == theirs)


# --- the parent -----------------------------------------------------------------------------------------------

def gpu_found() -> str | None:
    """The GPU JAX sees, in a fresh process, or None."""
    r = subprocess.run([sys.executable, "-c", "import jax; d = jax.devices()[0]; print(d.platform, d.device_kind)"],
                       capture_output=True, text=True, env=dict(os.environ, JAX_PLATFORMS=""))
    words = r.stdout.strip().split(" ", 1) if r.returncode == 0 else []
    return words[1] if words and words[0] == "gpu" else None


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="the whole path in miniature, on a GPU or on the CPU alone")
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help="the JSON (default tt_jax/data/benchmarks/accelerator_<device>.json; with --quick a temporary file)",
    )
    p.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        what, *rest = args.child
        if what == "generation":
            integrator, seeds, repeats, population = rest
            print(json.dumps(generation(integrator, int(seeds), int(repeats), int(population))))
        else:
            print(json.dumps(measurement(*rest)))
        return 0

    device = gpu_found()
    if device is None and not args.quick:
        print("accelerator.py: no GPU found (JAX sees only the CPU); nothing measured. Run it where a GPU is lent: "
              "bash benchmarks/accelerator.sh")
        return 0
    platforms = (["gpu"] if device else []) + ["cpu"]
    s = dict(PAPER, population=15) if not args.quick else QUICK
    work = Path(tempfile.mkdtemp())
    export, plan, committed = EXPORT, ROOT / "tt_jax" / "data" / "confirmatory_plan.json", COMMITTED
    if args.quick:  # a 60-generation run of the default config, measured under the smoke plan
        export, plan, committed = work / "run", ROOT / "config" / "smoke" / "plan.json", None
        subprocess.run([sys.executable, str(ROOT / "scripts" / "evolve.py"), "--seed", "0", "--generations", "60",
                        "--out", str(export), "--no-progress"], cwd=ROOT, check=True, capture_output=True,
                       env=dict(os.environ, JAX_PLATFORMS="cpu"))

    result = dict(benchmark="accelerator", quick=args.quick, device=device or "none (CPU only)", settings=s,
                  figures={})
    for platform in platforms:
        f = result["figures"][platform] = {}
        f["generation_exact_1"] = child(platform, "generation", "exact", 1, s["generation_repeats"], s["population"])
        for n in s["seeds"]:
            f[f"generation_exact_{n}"] = child(platform, "generation", "exact", n, s["batch_repeats"], s["population"])
        for n in s["rk4_seeds"]:
            f[f"generation_rk4_{n}"] = child(platform, "generation", "rk4", n, s["rk4_repeats"], s["population"])
        f["measure_seed"] = child(platform, "measurement", export, plan, work / f"{platform}.json")
        for name, r in f.items():
            if name.startswith("generation"):
                memory = r["peak_device_bytes"]
                print(f"{platform} {name}: {r['seconds_per_seed_generation']:.4f} s per seed-generation "
                      f"(first call {r['first_call_s']:.1f} s" + (f", peak device memory {memory / 2**20:.0f} MiB)"
                                                                   if memory else ")"))
        print(f"{platform} measure_seed: {f['measure_seed']['seconds']:.1f} s; "
              + ", ".join(f"{k} {v:.1f} s" for k, v in f["measure_seed"]["stages"].items()))

    sys.path.insert(0, str(ROOT))
    from tt_jax.turn_taking.study import confirmatory

    registered = confirmatory.load_plan(plan)
    measured = {x: json.loads((work / f"{x}.json").read_text()) for x in platforms}
    compared = {}
    if "gpu" in measured:
        compared["gpu_vs_this_cpu"] = agreement(measured["gpu"], measured["cpu"], registered)
    if committed is not None:
        committed_numbers = json.loads(committed.read_text())["numbers"]
        compared.update({f"{x}_vs_committed": agreement(measured[x], committed_numbers, registered) for x in measured})
    if args.quick:
        compared["cpu_vs_cpu"] = agreement(measured["cpu"], measured["cpu"], registered)  # the path, not a finding
    result["bit_for_bit"] = compared
    for name, a in compared.items():
        print(
            f"{name}: switches {a['switches_equal']}/{a['dense_pairs']}, turn-taking {a['turn_taking_equal']}/"
            f"{a['dense_pairs']}, labels {a['labels_equal']}/{a['dense_pairs']}, base switches "
            f"{a['base_switches_equal']}/{a['base_pairs']}, whole file "
            f"{'equal' if a['whole_file_equal'] else 'differs'}"
        )
    sys.path.insert(0, str(HERE))
    from common import RESULTS, machine

    result["machine"] = machine()
    out = args.out or (
        work / "accelerator_quick.json"
        if args.quick
        else RESULTS / f"accelerator_{re.sub(r'[^0-9A-Za-z]+', '_', device).strip('_').lower()}.json"
    )
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
