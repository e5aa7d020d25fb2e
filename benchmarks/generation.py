"""Time one generation's evaluation at the paper's settings.

    python benchmarks/generation.py [--repeats 5] [--population 15] [--out benchmarks/results/generation.json]

Prints and writes: compile time (first call, including tracing), the median and spread of the wall time of
later calls (each a fresh generation: new populations and noise key), and the throughput in agent-RK4-steps/s,
counted as the work the paper defines (P^2 pairings x sum(T) neural steps x substeps x 2 agents); the work
the engine actually executes (a masked scan of max(T) steps per game) is reported beside it.
"""

from __future__ import annotations

import argparse
import json
import platform
import resource
import statistics
import time
from pathlib import Path

import jax

from tt_jax import network
from tt_jax.config import Config
from tt_jax.evaluate import Evaluator


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--population", type=int, default=15)
    p.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "generation.json")
    args = p.parse_args()

    config = Config().replace(ga={"population": args.population, "elites": min(4, args.population)})
    P, lengths, substeps = config.ga.population, config.game.episode_lengths, config.vehicle.substeps
    evaluator = Evaluator(config)

    def generation(i):
        pops = network.random_genomes(jax.random.PRNGKey(i), 2 * P, config.network)
        start = time.perf_counter()
        jax.block_until_ready(evaluator(pops[:P], pops[P:], jax.random.PRNGKey(1000 + i)))
        return time.perf_counter() - start

    compile_s = generation(0)
    times = [generation(i + 1) for i in range(args.repeats)]
    median = statistics.median(times)
    paper_work = P * P * sum(lengths) * substeps * 2
    executed_work = P * P * len(lengths) * max(lengths) * substeps * 2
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
        seconds_per_generation_median=median,
        seconds_per_generation_min=min(times),
        seconds_per_generation_max=max(times),
        repeats=args.repeats,
        agent_rk4_steps_per_generation=paper_work,
        agent_rk4_steps_per_s=paper_work / median,
        executed_agent_rk4_steps_per_generation=executed_work,
        executed_agent_rk4_steps_per_s=executed_work / median,
        traces=evaluator.traces,
        peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    )
    for key, value in result.items():
        print(f"{key:42s} {value:.4g}" if isinstance(value, float) else f"{key:42s} {value}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"written to {args.out}")


if __name__ == "__main__":
    main()
