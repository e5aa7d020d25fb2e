"""The engine against the plain NumPy reference (tt_jax/turn_taking/model/reference.py) on one generation's games.

    python benchmarks/engine_vs_numpy.py [--population 15] [--repeats 5]

Both play the same P^2 pairings at T = 500, 1000 and 1500 with sensor noise (RK4, the paper's settings). The
engine's figure is the median of `repeats` generations after compilation; the NumPy reference, being slow, is
timed on one generation. Writes tt_jax/data/benchmarks/engine_vs_numpy.json.
"""

from __future__ import annotations

import argparse
import time

import tt_jax

tt_jax.reproducible()  # (before jax: picks the number of CPU devices)

import jax
import numpy as np

from common import machine, timed, write
from tt_jax.run.evaluator import Evaluator
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import network, reference


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--population", type=int, default=15)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--integrator", choices=("rk4", "exact"), default="rk4",
                   help="the engine's integrator (default rk4, the reference's own method)")
    args = p.parse_args()
    P = args.population
    config = Config().replace(ga={"population": P, "elites": min(4, P)}, vehicle={"integrator": args.integrator})
    pops = network.random_genomes(jax.random.PRNGKey(0), 2 * P, config.network)
    pop_a, pop_b = pops[:P], pops[P:]
    work = P * P * sum(config.game.episode_lengths) * config.vehicle.substeps * 2

    evaluator = Evaluator(config)
    keys = iter(range(10_000))
    engine = timed(lambda: evaluator(pop_a, pop_b, jax.random.PRNGKey(next(keys))), args.repeats)

    ia, ib = np.meshgrid(np.arange(P), np.arange(P), indexing="ij")
    ga, gb = np.asarray(pop_a)[ia.ravel()], np.asarray(pop_b)[ib.ravel()]
    start = time.perf_counter()
    for T in config.game.episode_lengths:
        noise = config.game.sensor_noise * np.random.default_rng(T).uniform(-1, 1, (P * P, T, 2, 3))
        reference.play(ga, gb, noise, config)
    numpy_s = time.perf_counter() - start

    result = dict(
        benchmark="engine_vs_numpy",
        machine=machine(),
        integrator=args.integrator,
        population=P,
        episode_lengths=list(config.game.episode_lengths),
        agent_rk4_steps_per_generation=work,
        engine=dict(**engine, agent_rk4_steps_per_s=work / engine["median_s"]),
        numpy_reference=dict(seconds_per_generation=numpy_s, agent_rk4_steps_per_s=work / numpy_s),
        speedup=numpy_s / engine["median_s"],
    )
    print(f"engine: {engine['median_s']:.3f} s per generation (min {engine['min_s']:.3f}, max {engine['max_s']:.3f}),"
          f" {work / engine['median_s']:.3g} agent-RK4-steps/s; first call (compile) {engine['first_call_s']:.2f} s")
    print(f"numpy reference: {numpy_s:.1f} s per generation, {work / numpy_s:.3g} agent-RK4-steps/s")
    print(f"engine / numpy: {numpy_s / engine['median_s']:.1f}x")
    write("engine_vs_numpy", result)


if __name__ == "__main__":
    main()
