"""Do the two integrators give the same evolution statistics?

    python benchmarks/integrators.py [--population 15] [RUNS_RK4 RUNS_EXACT]

1. One generation at the paper's settings, the same populations and noise, played with RK4 and with the exact
   integrator: how many games end with identical turn counts, and how close the fitness of every agent is.
   (Games are chaotic, so a last-bit difference can change a long game; the statistics are what must agree.)
2. Given two folders of runs (e.g. from `evolve.py --seeds 0-3 --out RUNS` with each integrator), the mean and
   spread over seeds of the best fitness and turn performance at the end of the runs.
Writes tt_jax/data/benchmarks/integrators.json.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import tt_jax

tt_jax.reproducible()  # (before jax: picks the number of CPU devices)

import jax
import numpy as np

from common import write
from tt_jax.run import archive
from tt_jax.run.evaluator import Evaluator
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import network


def one_generation(P: int) -> dict:
    base = Config().replace(ga={"population": P, "elites": min(4, P)})
    pops = network.random_genomes(jax.random.PRNGKey(0), 2 * P, base.network)
    key = jax.random.PRNGKey(1)
    ev = {i: Evaluator(base.replace(vehicle={"integrator": i}))(pops[:P], pops[P:], key) for i in ("rk4", "exact")}
    same = (ev["rk4"].games.turn_a == ev["exact"].games.turn_a) & (ev["rk4"].games.turn_b == ev["exact"].games.turn_b)
    fa = np.stack([ev[i].fitness_a for i in ("rk4", "exact")])
    return dict(games=int(same.size), games_with_identical_turn_counts=float(same.mean()),
                fitness_correlation=float(np.corrcoef(fa)[0, 1]),
                max_fitness_difference=float(np.abs(fa[0] - fa[1]).max()),
                fitness_range=float(np.ptp(fa[0])))


def end_of_runs(folder: Path, last: int = 10) -> dict:
    runs = [archive.open_run(p) for p in sorted(folder.glob("seed*"))]
    final = {name: [float(np.mean(r.history()[name][-last:])) for r in runs]
             for name in ("best_fitness_a", "best_fitness_b", "turn_performance_a", "turn_performance_b")}
    return {name: dict(mean=float(np.mean(v)), std=float(np.std(v)), per_seed=v) for name, v in final.items()} | {
        "seeds": len(runs), "generations": int(len(runs[0].generations)), "averaged_over_last": last}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--population", type=int, default=15)
    p.add_argument("runs", nargs="*", type=Path, help="two folders of seed runs: RK4 first, exact second")
    args = p.parse_args()
    result = dict(benchmark="integrators", one_generation=one_generation(args.population))
    print("one generation:", result["one_generation"])
    if len(args.runs) == 2:
        result["runs"] = {"rk4": end_of_runs(args.runs[0]), "exact": end_of_runs(args.runs[1])}
        for name, stats in result["runs"].items():
            print(name, {k: (round(v["mean"], 4), round(v["std"], 4)) for k, v in stats.items() if isinstance(v, dict)})
    write("integrators", result)


if __name__ == "__main__":
    main()
