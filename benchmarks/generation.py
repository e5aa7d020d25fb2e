"""Time one generation's evaluation at the paper's settings.

    python benchmarks/generation.py [--repeats 5] [--population 15] [--integrator rk4|exact] [--seeds S]

Prints and writes (benchmarks/results/generation_<integrator>_<seeds>seeds.json): the first call (tracing and
compilation included), the median and spread of later calls (each a fresh generation: new populations and
noise), and the throughput in agent-RK4-steps/s: the work the paper defines (S x P^2 pairings x sum(T) neural
steps x substeps x 2 agents) over the median time. For the exact integrator that figure is the RK4-equivalent
rate (the same simulated time, far fewer operations).
"""

from __future__ import annotations

import argparse
import resource

import tt_jax  # noqa: F401  (before jax: picks the number of CPU devices)

import jax

from common import machine, timed, write
from tt_jax import network
from tt_jax.config import Config
from tt_jax.evaluate import Evaluator


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--population", type=int, default=15)
    p.add_argument("--integrator", choices=("rk4", "exact"), default="rk4")
    p.add_argument("--seeds", type=int, default=1, help="independent runs batched in one call")
    args = p.parse_args()
    S, P = args.seeds, args.population
    config = Config().replace(ga={"population": P, "elites": min(4, P)}, vehicle={"integrator": args.integrator})
    evaluator = Evaluator(config)
    calls = iter(range(10_000))

    def generation():
        i = next(calls)
        pops = network.random_genomes(jax.random.PRNGKey(i), 2 * P * S, config.network).reshape(S, 2 * P, -1)
        evaluator(pops[:, :P], pops[:, P:], jax.random.split(jax.random.PRNGKey(1000 + i), S))

    t = timed(generation, args.repeats)
    work = S * P * P * sum(config.game.episode_lengths) * config.vehicle.substeps * 2
    result = dict(benchmark="generation", machine=machine(), integrator=args.integrator, population=P, seeds=S,
                  episode_lengths=list(config.game.episode_lengths), substeps=config.vehicle.substeps, **t,
                  seconds_per_seed_generation=t["median_s"] / S, agent_rk4_steps_per_generation=work,
                  agent_rk4_steps_per_s=work / t["median_s"], traces=evaluator.traces,
                  peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    print(f"{args.integrator}, P={P}, {S} seed(s), {len(jax.devices())} device(s): "
          f"{t['median_s']:.3f} s per generation (min {t['min_s']:.3f}, max {t['max_s']:.3f}, {args.repeats} runs), "
          f"{t['median_s'] / S:.3f} s per seed, {work / t['median_s']:.3g} agent-RK4-steps/s; "
          f"first call {t['first_call_s']:.2f} s; traced {evaluator.traces}x; peak RSS {result['peak_rss_mb']:.0f} MB")
    write(f"generation_{args.integrator}_{S}seeds", result)


if __name__ == "__main__":
    main()
