"""Time per generation against population size P, against the seeds evolved in one program, and against episode
length T (the default config otherwise: the exact integrator), optionally beside an earlier revision.

    python benchmarks/scaling.py [--repeats 3] [--baseline REV] [--rounds 1]

Against P (6 to 30, and 60) and the seeds per program (1 to 64, at P = 15), each point is measured as
`benchmarks/generation.py` measures: a fresh process, its first call, then the median of `repeats` fresh
generations. With `--baseline REV` the same points are measured of revision REV, checked out in a temporary git
worktree, the two trees alternating `rounds` times at every point: the shared machine's speed swings, so only
figures of one call compare. The cost should grow with S P^2 and with sum(T); where it does not, fixed
overheads dominate. Writes tt_jax/data/benchmarks/scaling.json and scaling.png.
"""

from __future__ import annotations

import argparse
import contextlib

import tt_jax

tt_jax.reproducible()  # (before jax: picks the number of CPU devices)

import jax
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import ROOT, checked_out, machine, result_path, time_generations, write
from generation import child, combine, git
from tt_jax.turn_taking.config import Config

POPULATIONS = (6, 8, 11, 15, 21, 30, 60)
SEEDS = (1, 4, 16, 64)  # at P = 15


def point(trees: dict, population: int, seeds: int, args) -> dict:
    """One (P, S): each tree's generation.py measurement, the trees alternating round by round."""
    runs = {name: [] for name in trees}
    order = list(trees)
    for r in range(args.rounds):
        for name in order if r % 2 == 0 else order[::-1]:
            runs[name].append(child(trees[name], "exact", argparse.Namespace(
                population=population, seeds=seeds, repeats=args.repeats)))
    return {name: combine(rs) for name, rs in runs.items()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--baseline", default=None, metavar="REV", help="also time git revision REV at every point")
    p.add_argument("--rounds", type=int, default=1, help="alternating measurements of each tree at each point")
    args = p.parse_args()
    trees = {"this tree": ROOT}
    with contextlib.ExitStack() as stack:
        if args.baseline:
            trees["baseline"] = stack.enter_context(checked_out(args.baseline))
        by_p, by_seeds = {}, {}
        for P in POPULATIONS:
            by_p[P] = point(trees, P, 1, args)
            print(f"P={P:3d}: " + ", ".join(f"{n} {r['median_s']:.4f} s" for n, r in by_p[P].items()), flush=True)
        for S in SEEDS:
            by_seeds[S] = by_p[15] if S == 1 else point(trees, 15, S, args)
            print(f"{S:2d} seeds a program: " + ", ".join(
                f"{n} {r['seconds_per_seed_generation']:.4f} s a seed" for n, r in by_seeds[S].items()), flush=True)
    base = Config()
    by_t = {}
    for T in (100, 250, 500, 1000, 1500, 3000):
        by_t[T] = time_generations(base.replace(game={"episode_lengths": [T]}), 1, args.repeats)
        print(f"T={T:4d} (one length): {by_t[T]['median_s']:.3f} s per generation", flush=True)
    baseline = git("rev-parse", "--short", args.baseline) if args.baseline else None
    write("scaling", dict(benchmark="scaling", machine=machine(), integrator=base.vehicle.integrator,
                          this_tree=git("rev-parse", "--short", "HEAD"), baseline=baseline, rounds=args.rounds,
                          repeats=args.repeats, by_population=by_p, by_seeds=by_seeds, by_episode_length=by_t))

    fig, (left, middle, right) = plt.subplots(1, 3, figsize=(14, 4))
    for name in trees:
        label = name if name == "this tree" else f"baseline {baseline}"
        left.loglog(POPULATIONS, [by_p[P][name]["median_s"] for P in POPULATIONS], "o-", label=label)
        middle.semilogx(SEEDS, [by_seeds[S][name]["seconds_per_seed_generation"] for S in SEEDS], "o-", label=label)
    left.loglog(POPULATIONS, [by_p[15]["this tree"]["median_s"] * (P / 15) ** 2 for P in POPULATIONS], "--",
                label="∝ P² (through 15)")
    left.set(xlabel="population P", ylabel="seconds per generation", title="T = 500, 1000, 1500")
    left.legend()
    middle.set(xlabel="seeds in one program", ylabel="seconds per seed's generation", title="P = 15", ylim=(0, None))
    middle.legend()
    ts = sorted(by_t)
    right.loglog(ts, [by_t[T]["median_s"] for T in ts], "o-", label="measured")
    right.loglog(ts, [by_t[1500]["median_s"] * T / 1500 for T in ts], "--", label="∝ T (through T = 1500)")
    right.set(xlabel="episode length T (one length)", ylabel="seconds per generation", title="P = 15")
    right.legend()
    fig.suptitle(f"tt-jax generation time, {base.vehicle.integrator} integrator, {len(jax.devices())} "
                 f"{jax.default_backend().upper()} device(s)")
    fig.tight_layout()
    figure = result_path("scaling", "png")
    fig.savefig(figure, dpi=120)
    print(f"written to {figure}")


if __name__ == "__main__":
    main()
