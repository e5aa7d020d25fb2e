"""tt-jax's PCE model (tt_jax.pce) against the toolkit it was written from, on one generation of a published run.

    python benchmarks/pce_vs_toolkit.py [--run CS1_3n_seed_024] [--repeats 5] [--cores 2]
        [--toolkit-python /tmp/pce_venv/bin/python --toolkit-src /tmp/pce_bench/toolkit]
        [--toolkit-repeats 1] [--toolkit-generations 2]

The settings are those of the published run in tt_jax/data/pce_pub_data/RUN.json (CS1_3n_seed_024: one
self-paired population of 48, so 48 pairs, each playing 30 trials of 2,000 steps, DISTANCE performance, MIN
over trials), and the population is that run's last one (generation 2000).

- tt-jax: `tt_jax.pce.batch.evaluate.evaluate_pairs` of the 48 pairs (float64), the median of `repeats` calls after
  one call that compiles. As it is, it runs on one XLA CPU device (one core); the benchmark also times the
  same pairs split into one share per CPU device (tt_jax makes one per core), each evaluated by its own thread
  under `jax.default_device`: the benchmark's own split, not an API of tt_jax.pce. tt-jax has no PCE GA: its
  figures are evaluation only.
- toolkit (oist/ecsu-cnru-pce-simulation with pyevolver 0.7.0), only when given `--toolkit-python` (a scratch
  virtualenv's python that can import pyevolver, numpy, scipy, joblib) and `--toolkit-src` (a checkout of the
  toolkit, the folder holding its `pce` package); otherwise that side is skipped. Run in a child process of
  that python: (1) `Simulation.evaluate(population, seed)`, what pyevolver's `Evolution.run` calls once per
  generation, with `num_cores` joblib workers (their start excluded), `toolkit-repeats` times; (2) pyevolver's
  whole loop, `Evolution(...).run()` with pce/main.py's GA settings for `toolkit-generations` generations
  (`max_generation` one less: generations 0..max are evaluated) starting from the same population, writing
  its evo_*.json to a temporary folder as the published run did: its per-generation time includes the GA.

What was changed to run the toolkit (also written to the JSON as `toolkit_changes`):
- its `measures` package (oist-ecsu/statsmeasures 0.4.0, on GitLab, JVM-based through JPype and JIDT, not on
  PyPI) cannot be installed: pce/simulation.py imports it at the top, so a stub package replaces it, put on
  the child's PYTHONPATH only when `measures` does not import there: `initJVM` / `shutdownJVM` do nothing and
  the three measures (SHANNON_ENTROPY, MI, TE performance) raise NotImplementedError. CS1 uses DISTANCE,
  which never calls them.
- current numpy, scipy and joblib from PyPI instead of the toolkit's pins (numpy 1.19.0, scipy 1.5.1, joblib
  0.16.0 do not install on this Python); none of the toolkit's own files is edited. Its other requirements
  (plotting, pygame, sklearn, ...) are not installed: evaluation and evolution do not import them.
- pyevolver installed from a copy of its repository at tag 0.7.0 (`pip install DIR`); the toolkit (no
  setup.py) is put on the child's PYTHONPATH from `--toolkit-src`.

The machine is shared with long background jobs: the load average is recorded before and after each side,
and figures from different runs of this script do not compare. Writes tt_jax/data/benchmarks/pce_vs_toolkit.json.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = ROOT / "tt_jax" / "data" / "pce_pub_data"
GENERATIONS = 2000  # the published run's last generation: it evaluated generations 0..2000

TOOLKIT_CHANGES = [
    "measures (oist-ecsu/statsmeasures 0.4.0, GitLab, JVM-based via JPype/JIDT, not on PyPI) replaced by a stub "
    "package on the child's PYTHONPATH: initJVM/shutdownJVM do nothing; get_shannon_entropy_dd_simplified, "
    "compute_mi_kraskov, compute_transfer_entropy_kraskov_reciprocal raise NotImplementedError (SHANNON_ENTROPY, "
    "MI and TE performance only; CS1 uses DISTANCE)",
    "numpy, scipy, joblib: current releases from PyPI instead of the pinned numpy 1.19.0, scipy 1.5.1, "
    "joblib 0.16.0; pytictoc from PyPI; the toolkit's plotting, pygame, sklearn and other requirements "
    "not installed (evaluation and evolution do not import them)",
    "pyevolver installed with pip from a copy of its repository at tag 0.7.0; the toolkit (no setup.py) put on "
    "PYTHONPATH from --toolkit-src; none of either's files edited",
    "Simulation built from the run's simulation.json with num_cores set to --cores (the published run used 48)",
]

STUBS = {
    "measures/__init__.py": "",
    "measures/utils/__init__.py": "",
    "measures/utils/jidt.py": "def initJVM():\n    pass\n\n\ndef shutdownJVM():\n    pass\n",
    "measures/parametric/__init__.py": "",
    "measures/parametric/entropy_shannon_binned.py":
        "def get_shannon_entropy_dd_simplified(*args, **kwargs):\n    raise NotImplementedError('stub')\n",
    "measures/jidt/__init__.py": "",
    "measures/jidt/mi_kraskov.py": "def compute_mi_kraskov(*args, **kwargs):\n    raise NotImplementedError('stub')\n",
    "measures/jidt/transfer_entropy_continuous.py":
        "def compute_transfer_entropy_kraskov_reciprocal(*args, **kwargs):\n    raise NotImplementedError('stub')\n",
}
MEASURES = ("measures.utils.jidt", "measures.parametric.entropy_shannon_binned", "measures.jidt.mi_kraskov",
            "measures.jidt.transfer_entropy_continuous")


def load_average() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


# ---- the toolkit side: runs in the toolkit's python, imports neither jax nor tt_jax ----

def _import_toolkit() -> None:
    """Run in each joblib worker before the timing: the import of pce and scipy there is not a generation's."""
    import pce.simulation  # noqa: F401

def children_cpu_s() -> float:
    """CPU seconds (user + system) of this process's living children, the joblib (loky) workers, from /proc:
    getrusage counts only children that have ended."""
    total, me = 0, os.getpid()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == me:  # fields after the command: state, ppid, ..., utime (12th), stime (13th)
            total += int(fields[11]) + int(fields[12])
    return total / os.sysconf("SC_CLK_TCK")


def toolkit_worker(args) -> None:
    import statistics
    from importlib import metadata

    import numpy as np
    from joblib import Parallel, delayed
    from pce.simulation import Simulation
    from pyevolver.evolution import Evolution

    record = json.loads(Path(args.fixture).read_text())
    sim_settings = dict(record["simulation"], num_cores=args.cores)
    population = np.array(record["population_unsorted"])  # [num_pop, pop_size, genes], as evaluated
    Parallel(n_jobs=args.cores)(delayed(_import_toolkit)() for _ in range(args.cores))  # start the workers

    sim = Simulation(**sim_settings)
    seed = 0  # Simulation.evaluate ignores its random_seed argument
    times, cpu = [], []
    for _ in range(args.toolkit_repeats):
        w, c = time.perf_counter(), time.process_time() + children_cpu_s()
        performances = sim.evaluate(population.copy(), seed)
        times.append(time.perf_counter() - w)
        cpu.append(time.process_time() + children_cpu_s() - c)
    median = statistics.median(times)
    evaluation = dict(median_s=median, min_s=min(times), max_s=max(times), repeats=len(times),
                      cpu_s=statistics.median(cpu), busy_cores=statistics.median(cpu) / median,
                      performances=np.asarray(performances)[0].tolist())

    evolution = None
    if args.toolkit_generations > 0:
        eval_times = []

        def timed_evaluate(populations, random_seed):
            start = time.perf_counter()
            out = sim.evaluate(populations, random_seed)
            eval_times.append(time.perf_counter() - start)
            return out

        cpu_before = time.process_time() + children_cpu_s()
        with tempfile.TemporaryDirectory() as folder:
            evo = Evolution(  # pce/main.py's settings; checkpoint_interval as main.py sets it for --max_gen 2000
                random_seed=int(record["source"]["run"].rsplit("_", 1)[-1]), population=population.copy(),
                num_populations=sim_settings["num_pop"], shuffle_agents=True,
                population_size=sim_settings["pop_size"], genotype_size=sim.genotype_size,
                evaluation_function=timed_evaluate, performance_objective="MAX", fitness_normalization_mode="FPS",
                selection_mode="RWS", reproduce_from_elite=False, reproduction_mode="GENETIC_ALGORITHM",
                mutation_variance=0.1, elitist_fraction=0.05, mating_fraction=0.85, crossover_probability=0.5,
                crossover_mode="UNIFORM", crossover_points=None, folder_path=folder,
                max_generation=args.toolkit_generations - 1, termination_function=None,
                checkpoint_interval=int(np.ceil(GENERATIONS / 10)))
            start = time.perf_counter()
            evo.run()
            total = time.perf_counter() - start
        busy = (time.process_time() + children_cpu_s() - cpu_before) / total
        n = len(eval_times)
        evolution = dict(generations=n, total_s=total, seconds_per_generation=total / n, busy_cores=busy,
                         evaluation_s=eval_times, ga_and_bookkeeping_s_per_generation=(total - sum(eval_times)) / n)

    print(json.dumps(dict(
        python=sys.version.split()[0], numpy=np.__version__, joblib=metadata.version("joblib"),
        scipy=metadata.version("scipy"), pyevolver=metadata.version("pyevolver"), cores=args.cores,
        joblib_n_jobs=args.cores, affinity=sorted(os.sched_getaffinity(0)), evaluation=evaluation,
        evolution=evolution)))


def run_toolkit(args, fixture: Path) -> tuple[dict, list[str]]:
    """The toolkit worker in a child process of --toolkit-python, the stub `measures` added where needed."""
    src = Path(args.toolkit_src).resolve()
    if not (src / "pce" / "simulation.py").is_file():
        sys.exit(f"pce_vs_toolkit.py: {src} holds no pce/simulation.py; pass the toolkit's checkout as --toolkit-src")
    changes = list(TOOLKIT_CHANGES)
    with tempfile.TemporaryDirectory() as stubs:
        path = [str(src)]
        probe = subprocess.run([args.toolkit_python, "-c", "import " + ", ".join(MEASURES)],
                               env=dict(os.environ, PYTHONPATH=str(src)), capture_output=True, text=True)
        if probe.returncode != 0:
            for name, text in STUBS.items():
                (Path(stubs) / name).parent.mkdir(parents=True, exist_ok=True)
                (Path(stubs) / name).write_text(text)
            path.append(stubs)
        else:
            changes[0] = "measures imported as installed (no stub needed)"
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(path))
        cmd = [args.toolkit_python, str(Path(__file__).resolve()), "--worker", "--fixture", str(fixture),
               "--cores", str(args.cores), "--toolkit-repeats", str(args.toolkit_repeats),
               "--toolkit-generations", str(args.toolkit_generations)]
        out = subprocess.run(cmd, env=env, cwd=src, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"pce_vs_toolkit.py: the toolkit side failed:\n{out.stderr[-3000:]}")
    for line in out.stdout.splitlines()[:-1]:  # pyevolver's per-generation lines
        print("  toolkit:", line)
    result = json.loads(out.stdout.strip().splitlines()[-1])
    commit = subprocess.run(["git", "-C", str(src), "rev-parse", "HEAD"], capture_output=True, text=True)
    result["commit"] = commit.stdout.strip() if commit.returncode == 0 else None
    # the checkout is named by its commit above, not by this machine's path to it
    return result, changes


# ---- the tt-jax side ----

def run_tt_jax(fixture: Path, repeats: int) -> dict:
    import statistics
    from concurrent.futures import ThreadPoolExecutor

    import tt_jax

    tt_jax.reproducible()  # (before any JAX computation: one CPU device per core)

    import jax
    import numpy as np

    from tt_jax.pce.analysis.pubdata import load_run
    from tt_jax.pce.batch.evaluate import evaluate_pairs

    run = load_run(fixture)
    params, ga, gb = run.params, run.genotypes_a, run.genotypes_b
    devices = jax.devices()
    shares = np.array_split(np.arange(len(ga)), len(devices))

    def one_device():
        return evaluate_pairs(params, ga, gb).performance

    def share(device, index):
        with jax.default_device(device):  # thread-local, like evaluate_pairs' own jax.enable_x64
            return evaluate_pairs(params, ga[index], gb[index]).performance

    pool = ThreadPoolExecutor(len(devices))

    def all_devices():
        return np.concatenate(list(pool.map(share, devices, shares)))

    def timed(fn):
        start = time.perf_counter()
        first_out = fn()
        first = time.perf_counter() - start
        walls, cpus = [], []
        for _ in range(repeats):
            w, c = time.perf_counter(), time.process_time()
            out = fn()
            walls.append(time.perf_counter() - w)
            cpus.append(time.process_time() - c)
        assert np.array_equal(out, first_out)
        median = statistics.median(walls)
        return dict(first_call_s=first, median_s=median, min_s=min(walls), max_s=max(walls), repeats=repeats,
                    cpu_s=statistics.median(cpus), busy_cores=statistics.median(cpus) / median), out

    single, perf_single = timed(one_device)
    split, perf_split = timed(all_devices)
    pool.shutdown()
    return dict(one_device=single, split_over_devices=dict(**split, devices=len(devices)),
                performances=perf_single.tolist(),
                max_abs_diff_split_vs_one_device=float(np.max(np.abs(perf_split - perf_single))),
                max_abs_diff_vs_recorded=float(np.max(np.abs(perf_single - run.recorded))),
                affinity=sorted(os.sched_getaffinity(0)), devices=[str(d) for d in devices])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--run", default="CS1_3n_seed_024", help="a published run of tt_jax/data/pce_pub_data")
    p.add_argument("--repeats", type=int, default=5, help="tt-jax calls timed after the first (default 5)")
    p.add_argument("--cores", type=int, default=2, help="the toolkit's num_cores (joblib workers; default 2)")
    p.add_argument("--toolkit-python", help="python of the scratch virtualenv that runs the toolkit")
    p.add_argument("--toolkit-src", help="the toolkit's checkout (the folder holding pce/)")
    p.add_argument("--toolkit-repeats", type=int, default=1, help="Simulation.evaluate calls timed (default 1)")
    p.add_argument("--toolkit-generations", type=int, default=2,
                   help="generations of pyevolver's Evolution.run to time (default 2; 0: skip it)")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--fixture", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.worker:
        return toolkit_worker(args)
    if (args.toolkit_python is None) != (args.toolkit_src is None):
        p.error("--toolkit-python and --toolkit-src go together")
    fixture = FIXTURES / f"{args.run}.json"
    if not fixture.is_file():
        p.error(
            f"no published run {fixture}; choose one of: {', '.join(f.stem for f in sorted(FIXTURES.glob('*.json')))}"
        )

    sys.path.insert(0, str(Path(__file__).parent))
    from common import machine, write

    import numpy as np

    record = json.loads(fixture.read_text())
    sim = record["simulation"]
    pairs = len(record["population_unsorted"][0])
    load = {"before_tt_jax": load_average()}
    ours = run_tt_jax(fixture, args.repeats)
    load["after_tt_jax"] = load_average()
    one, split = ours["one_device"], ours["split_over_devices"]
    print(
        f"tt-jax, one device: {one['median_s']:.3f} s per generation (min {one['min_s']:.3f}, max {one['max_s']:.3f}, "
        f"{one['busy_cores']:.2f} cores busy); first call (compile) {one['first_call_s']:.2f} s"
    )
    print(f"tt-jax, split over {split['devices']} devices: {split['median_s']:.3f} s per generation "
          f"(min {split['min_s']:.3f}, max {split['max_s']:.3f}, {split['busy_cores']:.2f} cores busy)")
    print(f"tt-jax against the recorded performances: max |diff| {ours['max_abs_diff_vs_recorded']:.3g}")

    toolkit, changes = None, None
    if args.toolkit_python:
        load["before_toolkit"] = load_average()
        toolkit, changes = run_toolkit(args, fixture)
        load["after_toolkit"] = load_average()
        theirs = np.array(toolkit["evaluation"].pop("performances"))
        toolkit["evaluation"]["max_abs_diff_vs_tt_jax"] = float(np.max(np.abs(theirs - np.array(ours["performances"]))))
        ev, evo = toolkit["evaluation"], toolkit["evolution"]
        print(f"toolkit Simulation.evaluate, {args.cores} joblib workers: {ev['median_s']:.1f} s per generation "
              f"({ev['busy_cores']:.2f} cores busy; max |diff| to tt-jax {ev['max_abs_diff_vs_tt_jax']:.3g})")
        if evo:
            print(f"toolkit Evolution.run, {evo['generations']} generations: {evo['seconds_per_generation']:.1f} s per "
                  f"generation ({evo['busy_cores']:.2f} cores busy), of which GA and bookkeeping "
                  f"{evo['ga_and_bookkeeping_s_per_generation']:.3f} s")
    else:
        print("skipping the toolkit side: pass --toolkit-python PY --toolkit-src DIR (a scratch virtualenv with "
              "pyevolver 0.7.0, numpy, scipy, joblib, and a checkout of oist/ecsu-cnru-pce-simulation)")
    ours.pop("performances")

    evaluations = GENERATIONS + 1
    summary = dict(cores_available=len(os.sched_getaffinity(0)), toolkit_joblib_workers=args.cores,
                   busy_cores=dict(tt_jax=one["busy_cores"], tt_jax_split=split["busy_cores"]),
                   tt_jax_s_per_generation=one["median_s"], tt_jax_split_s_per_generation=split["median_s"],
                   projected_published_run_h=dict(tt_jax=one["median_s"] * evaluations / 3600,
                                                  tt_jax_split=split["median_s"] * evaluations / 3600))
    if toolkit:
        evo = toolkit["evolution"]
        theirs = evo["seconds_per_generation"] if evo else toolkit["evaluation"]["median_s"]
        summary.update(toolkit_s_per_generation=theirs,
                       toolkit_figure="Evolution.run (evaluation and GA)" if evo else "Simulation.evaluate only",
                       toolkit_evaluation_s_per_generation=toolkit["evaluation"]["median_s"],
                       ratio_toolkit_over_tt_jax=theirs / one["median_s"],
                       ratio_toolkit_over_tt_jax_split=theirs / split["median_s"])
        summary["projected_published_run_h"]["toolkit"] = theirs * evaluations / 3600
        summary["busy_cores"]["toolkit"] = (evo or toolkit["evaluation"])["busy_cores"]
        print(f"toolkit / tt-jax: {summary['ratio_toolkit_over_tt_jax']:.0f}x (one device), "
              f"{summary['ratio_toolkit_over_tt_jax_split']:.0f}x (split over the devices)")
    print("projected time of the published run's generations 0..2000: "
          + ", ".join(f"{k} {v:.2f} h" for k, v in summary["projected_published_run_h"].items()))
    print(f"load average (1, 5, 15 min): {load}")

    result = dict(
        benchmark="pce_vs_toolkit",
        machine=dict(**machine(), nproc=len(os.sched_getaffinity(0))),
        shared_machine="the machine was shared with long background jobs while this ran (see load_average): "
                       "summary.busy_cores (CPU seconds over wall seconds, joblib workers included) says how much of "
                       "the 2 cores each side got; figures from different runs do not compare",
        load_average=load,
        run=dict(fixture=str(fixture.relative_to(ROOT)), source=record["source"]["run"], pairs=pairs,
                 pairing="self: both agents of pair i carry genotype i of the one population" if sim["self_pairing"]
                 else "two populations: pair i is genotype i of each", population_size=sim["pop_size"],
                 num_pop=sim["num_pop"], trials=sim["num_trials"], steps=sim["num_steps"],
                 neurons=sim["num_neurons"], performance=sim["performance_function"],
                 aggregation=sim["aggregation_function"], population_of_generation=record["generation"],
                 published_run_evaluations=evaluations),
        versions=dict(tt_jax_python=sys.version.split()[0], jax=__import__("jax").__version__, numpy=np.__version__),
        tt_jax=ours, toolkit=toolkit, toolkit_changes=changes, summary=summary,
    )
    write("pce_vs_toolkit", result)


if __name__ == "__main__":
    main()
