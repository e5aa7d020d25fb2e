"""Replays in evolution's layout against play_pairs' vmap: the same games, and how much faster?

    python benchmarks/replay_layout.py [--run docs/runs/seed9] [--games 4096] [--repeats 3]

Cross-generation couplings of an export's best pairs (the games the coupling matrices and the confirmatory
measurement play), noise-free and with the evolution's noise: replay.statistics (batch on the trailing axis,
noise drawn step by step) against replay.play_pairs + pair_statistics (a vmap over games). Reports whether every
statistic is equal game for game, and the median time of each. Writes tt_jax/data/benchmarks/replay_layout.json.
"""

from __future__ import annotations

import argparse

import tt_jax

tt_jax.reproducible()  # (before jax: picks the number of CPU devices)

import jax
import numpy as np

from common import machine, timed, write
from tt_jax.run.archive import open_run
from tt_jax.run.select import best_pairs
from tt_jax.turn_taking.batch import replay


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", default="docs/runs/seed9")
    p.add_argument("--games", type=int, default=4096)
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    if args.games % 2048:
        p.error("--games must be a multiple of 2048 (the vmap side plays calls of 2048 games, as the code did)")
    run = open_run(args.run)
    a, b = best_pairs(run, [int(g) for g in run.generations if g % 10 == 0])
    rng = np.random.default_rng(0)
    i, j = rng.integers(0, len(a), args.games), rng.integers(0, len(b), args.games)
    genomes_a, genomes_b = np.asarray(a)[i], np.asarray(b)[j]
    keys = np.asarray(jax.random.split(jax.random.PRNGKey(0), args.games))
    config, out = run.config, dict(run=args.run, games=args.games, steps=args.steps, machine=machine(), cases=[])
    for amplitude in (0.0, config.game.sensor_noise):
        def trailing():
            return replay.statistics(genomes_a, genomes_b, keys, amplitude, config, args.steps, 2048)

        def vmapped():
            stats = [replay.pair_statistics(replay.play_pairs(
                genomes_a[k:k + 2048], genomes_b[k:k + 2048], keys[k:k + 2048], np.full(2048, amplitude, np.float32),
                config, args.steps, record=False), config) for k in range(0, args.games, 2048)]
            return replay.PairStatistics(*(np.concatenate(x) for x in zip(*stats)))

        new, old = trailing(), vmapped()
        equal = {name: bool(np.array_equal(getattr(new, name), getattr(old, name))) for name in new._fields}
        case = dict(noise_amplitude=amplitude, equal=equal, taking_turns_share=float(np.mean(old.switches > 0)),
                    trailing=timed(trailing, args.repeats), vmap=timed(vmapped, args.repeats))
        case["speedup"] = case["vmap"]["median_s"] / case["trailing"]["median_s"]
        out["cases"].append(case)
        print(f"noise {amplitude:g}: equal {all(equal.values())} ({equal}); trailing "
              f"{case['trailing']['median_s']:.2f} s, vmap {case['vmap']['median_s']:.2f} s, x{case['speedup']:.2f}"
              f" for {args.games} games of {args.steps} steps", flush=True)
    write("replay_layout", out)


if __name__ == "__main__":
    main()
