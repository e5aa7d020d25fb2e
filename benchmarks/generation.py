"""Time one generation's evaluation at the paper's settings.

    python benchmarks/generation.py [--repeats 5] [--population 15] [--integrator rk4|exact] [--seeds S]

Prints and writes: compile time (first call, including tracing), the median and spread of the wall time of
later calls (each a fresh generation: new populations and noise key), and the throughput in agent-RK4-steps/s:
the work the paper defines (P^2 pairings x sum(T) neural steps x substeps x 2 agents) over the median time.
For the exact integrator that figure is the RK4-equivalent rate (the same simulated time, fewer operations).
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import statistics
import time
from pathlib import Path

from tt_jax import network  # before jax: tt_jax picks the number of CPU devices

import jax
from tt_jax.config import Config
from tt_jax.evaluate import Evaluator


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--population", type=int, default=15)
    p.add_argument("--integrator", choices=("rk4", "exact"), default="rk4")
    p.add_argument("--seeds", type=int, default=1, help="independent runs batched in one call")
    p.add_argument("--out", type=Path, default=None,
                   help="JSON file (default benchmarks/results/generation_<integrator>_<devices>dev.json)")
    args = p.parse_args()

    config = Config().replace(ga={"population": args.population, "elites": min(4, args.population)},
                              vehicle={"integrator": args.integrator})
    P, lengths, substeps = config.ga.population, config.game.episode_lengths, config.vehicle.substeps
    evaluator = Evaluator(config)

    S = args.seeds

    def generation(i):
        pops = network.random_genomes(jax.random.PRNGKey(i), 2 * P * S, config.network).reshape(S, 2 * P, -1)
        keys = jax.random.split(jax.random.PRNGKey(1000 + i), S)
        start = time.perf_counter()
        jax.block_until_ready(evaluator(pops[:, :P], pops[:, P:], keys))
        return time.perf_counter() - start

    compile_s = generation(0)
    times = [generation(i + 1) for i in range(args.repeats)]
    median = statistics.median(times)
    paper_work = S * P * P * sum(lengths) * substeps * 2
    result = dict(
        benchmark="generation",
        machine=f"{platform.machine()} {platform.processor() or ''}".strip(),
        cpu_count=__import__("os").cpu_count(),
        devices=[str(d) for d in jax.devices()],
        jax=jax.__version__,
        population=P,
        episode_lengths=list(lengths),
        substeps=substeps,
        integrator=config.vehicle.integrator,
        compile_plus_first_run_s=compile_s,
        seeds=S,
        seconds_per_generation_median=median,
        seconds_per_seed_generation=median / S,
        seconds_per_generation_min=min(times),
        seconds_per_generation_max=max(times),
        repeats=args.repeats,
        agent_rk4_steps_per_generation=paper_work,
        agent_rk4_steps_per_s=paper_work / median,
        traces=evaluator.traces,
        peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    )
    for key, value in result.items():
        print(f"{key:42s} {value:.4g}" if isinstance(value, float) else f"{key:42s} {value}")
    if args.out is None:
        args.out = Path(__file__).parent / "results" / f"generation_{args.integrator}_{len(jax.devices())}dev_{S}seeds.json"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"written to {args.out}")


if __name__ == "__main__":
    main()
