"""Shared helpers of the benchmarks: timing, machine description, result files."""

from __future__ import annotations

import contextlib
import json
import os
import platform
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

# in the package, the one copy of each figure: the commands' --help quote them from any install (tt_jax/data)
ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "tt_jax" / "data" / "benchmarks"


@contextlib.contextmanager
def checked_out(rev: str):
    """Revision `rev` of this repository in a temporary git worktree, removed afterwards: a tree to time beside
    this one."""
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "worktree", "add", "--detach", str(tree), rev], cwd=ROOT, check=True,
                       capture_output=True)
        try:
            yield tree
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, capture_output=True)


def machine() -> dict:
    import jax

    cpu = ""
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in open("/proc/cpuinfo") if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    from tt_jax.run.archive import computed_on  # platform, device kind, jax: what run.json records too

    return dict(cpu=cpu or platform.processor(), cores=os.cpu_count(), **computed_on(),
                devices=[str(d) for d in jax.devices()], python=platform.python_version(),
                load_average_1min=os.getloadavg()[0])  # what else ran: the machine's speed follows it


def timed(fn, repeats: int) -> dict:
    """Call fn() once to compile, then `repeats` times; fn must block until its result is ready."""
    start = time.perf_counter()
    fn()
    first = time.perf_counter() - start
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return dict(first_call_s=first, median_s=statistics.median(times), min_s=min(times), max_s=max(times),
                repeats=repeats)


def time_generations(config, seeds: int, repeats: int) -> dict:
    """`timed` on the evaluation of fresh generations (new populations and noise each call) of `seeds` runs
    batched in one call, with the paper's measure of work (S x P^2 pairings x sum(T) neural steps x substeps
    x 2 agents) and the rate it gives."""
    import jax

    import tt_jax

    # A --baseline revision may predate the folder per model, or the layers as folders. Decided by the files of
    # the tt_jax that was imported, not by trying imports: the editable install's finder would supply this tree's.
    package = Path(tt_jax.__file__).parent
    if (package / "turn_taking").is_dir():
        from tt_jax.run.evaluator import Evaluator
        from tt_jax.turn_taking.model import network
    elif (package / "batch").is_dir():
        from tt_jax.batch.evaluate import Evaluator
        from tt_jax.model import network
    else:
        from tt_jax import network
        from tt_jax.evaluate import Evaluator

    S, P = seeds, config.ga.population
    evaluator = Evaluator(config)
    calls = iter(range(10_000))

    def generation():
        i = next(calls)
        pops = network.random_genomes(jax.random.PRNGKey(i), 2 * P * S, config.network).reshape(S, 2 * P, -1)
        evaluator(pops[:, :P], pops[:, P:], jax.random.split(jax.random.PRNGKey(1000 + i), S))

    t = timed(generation, repeats)
    work = S * P * P * sum(config.game.episode_lengths) * config.vehicle.substeps * 2
    return dict(**t, agent_rk4_steps_per_generation=work, agent_rk4_steps_per_s=work / t["median_s"],
                traces=evaluator.traces)


def result_path(name: str, suffix: str) -> Path:
    """tt_jax/data/benchmarks/NAME.SUFFIX, or NAME_<platform>.SUFFIX off the CPU (a GPU's figures never replace
    the CPU's)."""
    import jax

    backend = jax.default_backend()
    RESULTS.mkdir(parents=True, exist_ok=True)
    return RESULTS / (f"{name}.{suffix}" if backend == "cpu" else f"{name}_{backend}.{suffix}")


def write(name: str, result: dict) -> Path:
    path = result_path(name, "json")
    path.write_text(json.dumps(result, indent=2) + "\n")
    print(f"written to {path}")
    return path
