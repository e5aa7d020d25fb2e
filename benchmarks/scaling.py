"""Time per generation against population size P and against episode length T (the default config otherwise:
the exact integrator).

    python benchmarks/scaling.py [--repeats 3]

The cost should grow with P^2 and with sum(T); where it does not, fixed overheads dominate. Writes
tt_jax/data/benchmarks/scaling.json and scaling.png.
"""

from __future__ import annotations

import argparse

import tt_jax

tt_jax.reproducible()  # (before jax: picks the number of CPU devices)

import jax
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import machine, result_path, time_generations, write
from tt_jax.turn_taking.config import Config


def seconds_per_generation(config: Config, repeats: int) -> dict:
    return time_generations(config, 1, repeats)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeats", type=int, default=3)
    args = p.parse_args()
    base = Config()
    by_p = {}
    for P in (5, 10, 15, 30, 60):
        by_p[P] = seconds_per_generation(base.replace(ga={"population": P, "elites": min(4, P)}), args.repeats)
        print(f"P={P:3d}: {by_p[P]['median_s']:.3f} s per generation, {by_p[P]['agent_rk4_steps_per_s']:.3g} steps/s")
    by_t = {}
    for T in (100, 250, 500, 1000, 1500, 3000):
        by_t[T] = seconds_per_generation(base.replace(game={"episode_lengths": [T]}), args.repeats)
        print(f"T={T:4d} (one length): {by_t[T]['median_s']:.3f} s per generation")
    write("scaling", dict(benchmark="scaling", machine=machine(), integrator=base.vehicle.integrator,
                          by_population=by_p, by_episode_length=by_t))

    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    ps = sorted(by_p)
    left.loglog(ps, [by_p[P]["median_s"] for P in ps], "o-", label="measured")
    left.loglog(ps, [by_p[15]["median_s"] * (P / 15) ** 2 for P in ps], "--", label="∝ P² (through P = 15)")
    left.set(xlabel="population P", ylabel="seconds per generation", title="T = 500, 1000, 1500")
    left.legend()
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
