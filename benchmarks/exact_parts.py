"""Where the exact path's generation spends its time: the compiled games of one generation (P = 15, one seed, both
devices) against variants with one part swapped for a few cheap operations, all in one process.

    python benchmarks/exact_parts.py [--rounds 10] [--calls 3]

Every variant is `jax.jit(play_generation)` compiled once, on the same 4 prepared generations; the rounds
rotate the variants' order and each round times `calls` calls of each, so that the shared machine's swings fall
on all of them alike. A part's cost is the base time less the time with that part made cheap (the cheap parts
compute other numbers: they only time). "fixed" is P = 2 (4 pairings): the per-step cost that does not grow with
the games; "one device" is the base on one of the two CPU devices (XLA still splits its largest kernels over both
cores), against which the second device's gain shows. Also reported: the kernels (fusions) and copies in each
step of the compiled scan, and the bytes of one device's weights that a step reads.
Writes tt_jax/data/benchmarks/exact_parts.json.
"""

from __future__ import annotations

import argparse
import contextlib
import re
import statistics
import time

import tt_jax

tt_jax.reproducible()  # before jax: the CPU devices and XLA's flags, as the commands have them

import jax
import numpy as np
from jax.sharding import Mesh

from common import machine, write
from tt_jax.run.evaluator import default_mesh
from tt_jax.turn_taking.batch import evaluate
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import network, sensors, vehicle


def cheap_vehicle(state, f1, f2, params):
    return state._replace(x=state.x + 0.1 * f1, y=state.y + 0.1 * f2, theta=state.theta + 0.01 * (f1 - f2))


def cheap_network(weights, y, context, net, veh):
    s = y[0] + 0.5 * y[1] + context[0] * weights.b1[0]
    return network.NetOutput(f1=s, f2=-s, prediction=0.9 * y, context=0.99 * context)


def cheap_observe(agents, net, game):
    d = agents.x[1] - agents.x[0] + agents.y[1] - agents.y[0]
    y = jax.numpy.stack([agents.theta, agents.theta[::-1], jax.numpy.stack([d, d])])
    return sensors.View(inputs=0.01 * y, turn=y[0] > 0)


@contextlib.contextmanager
def swapped(module, name, fn):
    """`module.name` replaced by fn while the variant is traced."""
    old = getattr(module, name)
    setattr(module, name, fn)
    try:
        yield
    finally:
        setattr(module, name, old)


def compiled(config: Config, swap=None, devices=None):
    """The variant compiled (on the first `devices` devices; None: all), and its 4 prepared generations."""
    mesh = default_mesh() if devices is None else Mesh(np.array(jax.devices()[:devices]), ("games",))
    P = config.ga.population
    inputs = []
    for i in range(4):
        pops = network.random_genomes(jax.random.PRNGKey(i), 2 * P, config.network).reshape(1, 2 * P, -1)
        inputs.append((pops[:, :P], pops[:, P:], jax.random.split(jax.random.PRNGKey(1000 + i), 1)))
    with swapped(*swap) if swap else contextlib.nullcontext():
        start = time.perf_counter()
        program = jax.jit(lambda a, b, k: evaluate.play_generation(a, b, k, config, mesh)).lower(*inputs[0]).compile()
    return program, inputs, time.perf_counter() - start


DTYPE_BYTES = {"pred": 1, "s8": 1, "u8": 1, "f16": 2, "bf16": 2, "s16": 2, "u16": 2, "f32": 4, "s32": 4, "u32": 4,
               "f64": 8, "s64": 8, "u64": 8, "c64": 8, "c128": 16}
DEFINITION = re.compile(r"^\s*(?:ROOT )?%([\w.\-]+) = (\w+)\[([\d,]*)\]")


def _bytes(dtype: str, dims: str) -> int:
    return DTYPE_BYTES[dtype] * int(np.prod([int(d) for d in dims.split(",") if d] or [1]))


def step_kernels(program) -> dict:
    """Fusions and copies in the body of the compiled scan's first stage (its widest), and for each kernel the
    bytes it writes (its output) and reads (its operands, each counted once: a broadcast operand is read once
    per use in the kernel's loop, but from cache)."""
    bodies = re.findall(r"\n%wide[\w.\-]+ \(.*?\) -> .*? \{\n(.*?)\n\}", program.as_text(), re.S)
    lines = bodies[0].splitlines() if bodies else []
    shapes = {m.group(1): _bytes(m.group(2), m.group(3)) for m in map(DEFINITION.match, lines) if m}
    kernels = []
    for line in lines:
        m, call = DEFINITION.match(line), re.search(r" (fusion|copy)\((.*?)\)", line)
        if m and call:
            operands = re.findall(r"%([\w.\-]+)", call.group(2))
            kernels.append(dict(name=m.group(1), writes=shapes[m.group(1)],
                                reads=sum(shapes.get(o, 0) for o in dict.fromkeys(operands))))
    return dict(fusions=sum(" fusion(" in line for line in lines), copies=sum(" copy(" in line for line in lines),
                kernels=kernels, reads=sum(k["reads"] for k in kernels), writes=sum(k["writes"] for k in kernels))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=10)
    p.add_argument("--calls", type=int, default=3)
    args = p.parse_args()
    base = Config()
    variants = {
        "base": (base, None),
        "cheap network": (base, (network, "step", cheap_network)),
        "cheap vehicle": (base, (vehicle, "exact_advance", cheap_vehicle)),
        "cheap sensors": (base, (sensors, "observe", cheap_observe)),
        "fixed (P = 2)": (base.replace(ga={"population": 2, "elites": 1}), None),
        "one device": (base, None, 1),
    }
    built = {name: compiled(*v) for name, v in variants.items()}
    times = {name: [] for name in built}
    names = list(built)
    for r in range(args.rounds):
        for name in names[r % len(names):] + names[:r % len(names)]:
            program, inputs, _ = built[name]
            for i in range(args.calls):
                start = time.perf_counter()
                jax.block_until_ready(program(*inputs[(r + i) % 4]))
                times[name].append(time.perf_counter() - start)
    median = {name: statistics.median(t) for name, t in times.items()}
    result = {name: dict(median_s=median[name], min_s=min(times[name]), compile_s=built[name][2])
              for name in names}
    for name in names:
        share = "" if name == "base" else f", base less this: {1e3 * (median['base'] - median[name]):.1f} ms"
        print(f"{name:>14}: {1e3 * median[name]:.1f} ms (min {1e3 * min(times[name]):.1f}){share}")
    kernels = step_kernels(built["base"][0])
    devices, n = len(jax.devices()), base.ga.population ** 2
    weight_bytes = network.genome_size(base.network) * 2 * 4 * -(-n // devices)  # both agents, float32
    print(f"each step: {kernels['fusions']} fusions, {kernels['copies']} copies; one device's weights: "
          f"{weight_bytes / 1024:.0f} KiB read each step")
    print(f"one device's step, kernel by kernel: {kernels['reads'] / 1024:.0f} KiB read, "
          f"{kernels['writes'] / 1024:.0f} KiB written")
    for k in sorted(kernels["kernels"], key=lambda k: -k["reads"] - k["writes"])[:8]:
        print(f"  {k['name']:>32}: reads {k['reads'] / 1024:6.1f} KiB, writes {k['writes'] / 1024:6.1f} KiB")
    write("exact_parts", dict(benchmark="exact_parts", machine=machine(), population=base.ga.population,
                              rounds=args.rounds, calls=args.calls, variants=result, step=kernels,
                              weight_bytes_per_device_step=weight_bytes))


if __name__ == "__main__":
    main()
