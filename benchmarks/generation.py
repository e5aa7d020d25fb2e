"""Time one generation's evaluation at the paper's settings: both integrators side by side, and optionally the
same measurement of an earlier revision in the same run.

    python benchmarks/generation.py [--repeats 5] [--population 15] [--seeds S] [--integrator both|exact|rk4]
                                    [--baseline REV] [--rounds 1]

Every measurement runs in a fresh process: the first call (tracing, compilation and one generation), then the
median and spread of `repeats` later calls, each a fresh generation (new populations and noise). With
`--baseline REV` (a commit, a tag, HEAD~1), the same measurement is made of revision REV checked out in a
temporary git worktree, alternating with this tree's, `rounds` times each: the shared machine's speed varies by
2x from hour to hour, so only figures from one run compare. Throughput is in agent-RK4-steps/s: the work the
paper defines (S x P^2 pairings x sum(T) neural steps x substeps x 2 agents) over the median time; for the exact
integrator it is the RK4-equivalent rate (the same simulated time, far fewer operations).
Writes tt_jax/data/benchmarks/generation_<S>seeds.json (`_<platform>` added off the CPU).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from common import ROOT, checked_out

TARGETS = {"exact": "0.05 s per generation, first call < 5 s", "rk4": ">= 2.5e8 agent-RK4-steps/s"}


def measure(integrator: str, population: int, seeds: int, repeats: int) -> dict:
    """In this process: time the evaluation of the tt_jax found first on sys.path (this tree's or a baseline's)."""
    import resource

    import tt_jax

    if hasattr(tt_jax, "reproducible"):  # before any JAX computation: the CPU devices, the instruction set (a
        tt_jax.reproducible()            # baseline tree older than reproducible() did it on import)

    import jax

    if (Path(tt_jax.__file__).parent / "turn_taking").is_dir():  # a baseline may predate the folder per model
        from tt_jax.turn_taking.config import Config
    else:
        from tt_jax.config import Config

    sys.path.insert(0, str(Path(__file__).parent))
    from common import time_generations

    config = Config().replace(ga={"population": population, "elites": min(4, population)},
                              vehicle={"integrator": integrator})
    t = time_generations(config, seeds, repeats)
    return dict(**t, seconds_per_seed_generation=t["median_s"] / seeds, devices=len(jax.devices()),
                peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def child(source: Path, integrator: str, args) -> dict:
    """`measure` in a fresh process whose tt_jax is the one in `source`."""
    env = dict(os.environ, PYTHONPATH=f"{source}{os.pathsep}{os.environ.get('PYTHONPATH', '')}")
    cmd = [sys.executable, str(Path(__file__)), "--measure", "--integrator", integrator, "--population",
           str(args.population), "--seeds", str(args.seeds), "--repeats", str(args.repeats)]
    out = subprocess.run(cmd, env=env, cwd=source, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"generation.py: the measurement in {source} failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def git(*argv) -> str:
    return subprocess.run(["git", *argv], cwd=ROOT, capture_output=True, text=True, check=True).stdout.strip()


def combine(runs: list[dict]) -> dict:
    """Several rounds of one measurement: the median of the rounds' medians, every round kept."""
    best = dict(runs[0])
    for name in ("median_s", "first_call_s", "seconds_per_seed_generation", "agent_rk4_steps_per_s"):
        best[name] = statistics.median(r[name] for r in runs)
    best["min_s"], best["max_s"] = min(r["min_s"] for r in runs), max(r["max_s"] for r in runs)
    best["rounds"] = [{k: r[k] for k in ("median_s", "min_s", "max_s", "first_call_s")} for r in runs]
    return best


def line(name: str, r: dict) -> str:
    return (f"{name:>12}: {r['median_s']:.3f} s per generation (min {r['min_s']:.3f}, max {r['max_s']:.3f}), "
            f"{r['seconds_per_seed_generation']:.3f} s per seed, {r['agent_rk4_steps_per_s']:.3g} agent-RK4-steps/s, "
            f"first call {r['first_call_s']:.2f} s, traced {r['traces']}x, peak RSS {r['peak_rss_mb']:.0f} MB")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--population", type=int, default=15)
    p.add_argument("--integrator", choices=("both", "rk4", "exact"), default="both")
    p.add_argument("--seeds", type=int, default=1, help="independent runs batched in one call")
    p.add_argument("--baseline", default=None, metavar="REV", help="also time git revision REV (e.g. HEAD~1)")
    p.add_argument("--rounds", type=int, default=1, help="alternating measurements of each (with --baseline)")
    p.add_argument("--measure", action="store_true", help=argparse.SUPPRESS)  # the child process
    args = p.parse_args()
    if args.measure:
        print(json.dumps(measure(args.integrator, args.population, args.seeds, args.repeats)))
        return
    integrators = ("exact", "rk4") if args.integrator == "both" else (args.integrator,)
    sources = {"this tree": ROOT}
    with contextlib.ExitStack() as stack:
        if args.baseline:
            commit = git("rev-parse", "--short", args.baseline)
            sources[f"{args.baseline} ({commit})"] = stack.enter_context(checked_out(commit))
        results = {i: {name: [] for name in sources} for i in integrators}
        for _ in range(args.rounds):
            for integrator in integrators:
                for name, source in sources.items():
                    results[integrator][name].append(child(source, integrator, args))

    sys.path.insert(0, str(ROOT))
    import tt_jax

    tt_jax.reproducible()

    from common import machine, write

    summary = {}
    print(f"P={args.population}, {args.seeds} seed(s), {args.repeats} repeats x {args.rounds} round(s)")
    for integrator, by_source in results.items():
        summary[integrator] = {name: combine(runs) for name, runs in by_source.items()}
        print(f"{integrator} (target: {TARGETS[integrator]})")
        for name, r in summary[integrator].items():
            print(line(name, r))
        if len(sources) == 2:
            new, old = summary[integrator].values()
            print(f"{'speed-up':>12}: {old['median_s'] / new['median_s']:.2f}x")
    write(f"generation_{args.seeds}seeds", dict(
        benchmark="generation", machine=machine(), population=args.population, seeds=args.seeds,
        repeats=args.repeats, rounds=args.rounds, baseline=args.baseline, targets=TARGETS, results=summary))


if __name__ == "__main__":
    main()
