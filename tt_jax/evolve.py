"""The host-side GA loop, its progress reporter and its command line (`scripts/evolve.py`).

Randomness: one key per run. Generation g uses fold_in(evolution_key, g), split into the evaluation's noise
and the two populations' mutations, so a resumed run draws exactly what an uninterrupted one would have.
"""

from __future__ import annotations

import argparse
import functools
import signal
import sys
import threading
from pathlib import Path
from typing import NamedTuple

import jax
import numpy as np

from tt_jax import archive, distributed, fitness, ga, network
from tt_jax.archive import ArchiveError
from tt_jax.config import Config, ConfigError
from tt_jax.evaluate import Evaluation, Evaluator, pair_scores

# Run control: may change when a run is resumed, since they do not change what a generation computes.
RUN_CONTROL = ("generations", "checkpoint_every")


class EvolutionError(RuntimeError):
    """The run cannot go on (e.g. a non-finite fitness); nothing of the failing generation is archived."""


class EvolutionResult(NamedTuple):
    path: Path
    generations: int  # generations archived
    interrupted: bool
    evaluator_traces: int  # how often the evaluation was traced by JAX in this process (1 when all is well)


def run_keys(seed: int) -> tuple[jax.Array, jax.Array]:
    """(key for the initial populations, key that generation g folds its number into)."""
    root = jax.random.PRNGKey(seed)
    return jax.random.fold_in(root, 0), jax.random.fold_in(root, 1)


def initial_populations(seed: int, config: Config) -> tuple[jax.Array, jax.Array]:
    key_a, key_b = jax.random.split(run_keys(seed)[0])
    P = config.ga.population
    pop_a, pop_b = network.random_genomes(key_a, P, config.network), network.random_genomes(key_b, P, config.network)
    return (pop_a, pop_a) if config.ga.structure == "one_population" else (pop_a, pop_b)


def selection_fitness(ev: Evaluation, config: Config) -> tuple[np.ndarray, np.ndarray]:
    """The fitness each population is ranked by, for the population structures of paper section 4.1:
    - two_populations (the paper's): F_a of eq. (7) for A, and likewise for B;
    - one_population: one population plays itself (A = B, self-play included); an agent's fitness is the
      mean of its F as player a and as player b;
    - same_genome: genome i carries both networks (A_i, B_i), which play only each other; its fitness is that
      pair's score (averaged over the episode lengths), the same for both halves, so they are selected together.
    """
    structure = config.ga.structure
    if structure == "one_population":
        f = (np.asarray(ev.fitness_a) + np.asarray(ev.fitness_b)) / 2
        return f, f
    if structure == "same_genome":
        f = np.diagonal(np.asarray(pair_scores(ev.games, config)), axis1=-2, axis2=-1)
        return f, f
    return np.asarray(ev.fitness_a), np.asarray(ev.fitness_b)


def generation_metrics(ev: Evaluation, sigma: float) -> dict[str, float]:
    """The per-generation line of metrics.jsonl (deterministic: no wall-clock figures)."""
    fa, fb = np.asarray(ev.fitness_a), np.asarray(ev.fitness_b)
    ia, ib = int(ga.rank(ev.fitness_a)[0]), int(ga.rank(ev.fitness_b)[0])
    tp = np.asarray(ev.turn_performance)
    pair = jax.tree.map(lambda x: np.asarray(x)[ia, ib], ev.games)
    return dict(
        best_fitness_a=fa[ia], best_fitness_b=fb[ib],
        mean_fitness_a=fa.mean(), mean_fitness_b=fb.mean(),
        turn_performance_a=tp[ia].mean(),  # the best A against all of B
        turn_performance_b=tp[:, ib].mean(),
        pair_turn_performance=tp[ia, ib],  # best A against best B, mean over episode lengths
        pair_switches=pair.switches.mean(),
        pair_mean_hold=np.mean(fitness.mean_hold(pair)),
        pair_turn_share_a=np.mean(fitness.turn_share_a(pair)),
        mutation_sigma=sigma,
    )


class _StopRequest:
    """Turns SIGINT/SIGTERM into a request that the loop honours between generations, so a save is never
    cut in half. A second signal stops at once (losing only the generations since the last step)."""

    def __init__(self):
        self.requested = False
        self._previous = {}

    def __enter__(self):
        if sys.platform != "win32" and _in_main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __exit__(self, *exc):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _model_part(config: Config) -> dict:
    data = config.to_dict()
    for name in RUN_CONTROL:
        data["ga"].pop(name)
    return data


def open_for_writing(out: Path, config: Config | None, seed: int | None, resume: bool, overrides: dict):
    """Check the request against the folder before touching anything; returns (config, seed).

    `overrides` maps config sections to changed fields (from command-line options). Raises ArchiveError or
    ConfigError with a one-line message for every bad combination."""
    if resume:
        if not archive.is_run(out):
            raise ArchiveError(f"--resume: {out} holds no run to resume; start one without --resume")
        manifest = archive.read_manifest(out)
        if manifest.get("engine", 1) != archive.ENGINE:
            raise ArchiveError(
                f"--resume: {out} was computed by tt-jax engine {manifest.get('engine', 1)} (threefry sensor noise); "
                f"this is engine {archive.ENGINE} (counter-based noise), which would continue it with other noise: "
                "analyse it as it is, or start a new run in another --out")
        saved = archive.read_config(out)
        requested = (config or saved).replace(**overrides)
        if _model_part(requested) != _model_part(saved):
            raise ConfigError(f"the requested config differs from the config of the run in {out}; resume without "
                              "--config or --integrator, or start a new run in another --out")
        if seed is not None and seed != manifest["seed"]:
            raise ArchiveError(f"--seed {seed} differs from the run's seed {manifest['seed']} in {out}")
        config, seed = requested, int(manifest["seed"])
    else:
        if archive.is_run(out):
            raise ArchiveError(f"{out} already holds a run; pass --resume to continue it, or choose another --out")
        if out.exists() and (not out.is_dir() or any(out.iterdir())):
            raise ArchiveError(f"{out} exists and is not an empty folder; choose another --out")
        config, seed = (config or Config()).replace(**overrides), 0 if seed is None else seed
    archive.probe_lock(out)
    return config, seed


def evolve(out, config: Config | None = None, seed: int | None = None, resume: bool = False,
           generations: int | None = None, checkpoint_every: int | None = None, integrator: str | None = None,
           progress: bool = True) -> EvolutionResult:
    """Evolve (or continue) the run in folder `out` up to `generations` generations."""
    return evolve_many([out], config, [seed], resume, generations, checkpoint_every, integrator, progress)[0]


def evolve_many(outs, config: Config | None = None, seeds=None, resume: bool = False,
                generations: int | None = None, checkpoint_every: int | None = None, integrator: str | None = None,
                progress: bool = True) -> list[EvolutionResult]:
    """Evolve several independent runs (one folder and seed each) in the same compiled calls: their populations
    are stacked on a leading axis, and each folder ends up as a single-seed run with that seed writes it."""
    outs = [Path(o) for o in outs]
    seeds = list(seeds) if seeds is not None else [None] * len(outs)
    if len(set(outs)) != len(outs):
        raise ArchiveError("two runs of one call share a folder; give each seed its own --out")
    overrides = {}
    run_control = {k: v for k, v in (("generations", generations), ("checkpoint_every", checkpoint_every)) if v is not None}
    if run_control:
        overrides["ga"] = run_control
    if integrator is not None:
        overrides["vehicle"] = {"integrator": integrator}
    opened = [open_for_writing(out, config, seed, resume, overrides) for out, seed in zip(outs, seeds)]
    configs = [c for c, _ in opened]
    if any(c != configs[0] for c in configs[1:]):
        raise ConfigError("runs resumed together must have the same config; resume them one at a time")
    config, seeds = configs[0], [s for _, s in opened]
    distributed.barrier("tt_jax: checked")  # every process checked the folders before process 0 writes
    D = network.genome_size(config.network)
    locks, writers = [], []
    try:
        for out, seed in zip(outs, seeds) if distributed.is_writer() else ():
            out.mkdir(parents=True, exist_ok=True)
            locks.append(archive.RunLock(out).acquire())
            if resume:
                writers.append(archive.Writer(out, config, seed))
                writers[-1].update_config(config)
            else:
                writers.append(archive.Writer.create(out, config, seed, D))
        return _loop(writers, outs, config, seeds, progress)
    finally:
        for writer in writers:
            writer.close()
        for lock in locks:
            lock.release()


@functools.partial(jax.jit, static_argnames="n_elites")
def _next_generation(pops, fit, key, sigma, rate, n_elites: int):
    """(elites best first, fitness best first, next population), for every run: leading axis S."""
    return jax.vmap(lambda p, f, k: _breed(p, f, k, sigma, rate, n_elites))(pops, fit, key)


def _breed(pop, fit, key, sigma, rate, n_elites: int):
    order = ga.rank(fit)
    elites = pop[order][:n_elites]
    return elites, fit[order], ga.reproduce(key, elites, pop.shape[0], rate, sigma)


def _loop(writers: list[archive.Writer], outs: list[Path], config: Config, seeds: list[int],
          progress: bool) -> list[EvolutionResult]:
    """The generations. `writers` is empty on every process but the writer (see tt_jax.distributed)."""
    def warn(line):
        print(f"evolve.py: {line}", file=sys.stderr)

    for writer in writers:
        writer.drop_unreadable_steps(warn)
        writer.sync_metrics()
    starts = [writer.latest_step() or 0 for writer in writers]
    if len(set(starts)) > 1:
        raise ArchiveError(f"the runs stopped at different generations ({', '.join(map(str, starts))}); "
                           "resume them one at a time")
    start = starts[0] if starts else 0
    for writer in writers:
        writer.record_machine(start, warn)
    if start:
        resumed = [writer.restore(start)["resume"] for writer in writers]
        pops_a = np.stack([np.asarray(r["pop_a"]) for r in resumed])
        pops_b = np.stack([np.asarray(r["pop_b"]) for r in resumed])
    else:
        initial = [initial_populations(seed, config) for seed in seeds]
        pops_a, pops_b = (np.stack([np.asarray(pops[i]) for pops in initial]) for i in (0, 1))
    start, pops_a, pops_b = distributed.from_writer((np.int64(start), pops_a, pops_b))  # the writer's state
    start = int(start)
    progress = progress and distributed.is_writer()
    total, every, E = config.ga.generations, config.ga.checkpoint_every, config.ga.elites
    evaluator = Evaluator(config)
    schedule = ga.mutation_schedule(config.ga)
    evolution_keys = [run_keys(seed)[1] for seed in seeds]
    chunks: list[list[dict]] = [[] for _ in outs]

    def save(step):
        for i, chunk in enumerate(chunks):
            if writers:  # only the writing process has writers
                stacked = {k: np.stack([c[k] for c in chunk]) for k in chunk[0] if k != "metrics"}
                stacked["metrics"] = {k: np.array([c["metrics"][k] for c in chunk]) for k in chunk[0]["metrics"]}
                writers[i].save(step, dict(pop_a=pops_a[i], pop_b=pops_b[i]), stacked)
            chunk.clear()

    bar = _progress_bar(start, total, progress)
    interrupted = False
    with _StopRequest() as stop:
        g = start
        while g < total:
            keys = np.stack([np.asarray(jax.random.split(jax.random.fold_in(k, g), 3)) for k in evolution_keys])
            sigma = float(schedule(g))
            ev = evaluator(pops_a, pops_b, keys[:, 0])
            fit_a, fit_b = selection_fitness(ev, config)
            ev = ev._replace(fitness_a=fit_a, fitness_b=fit_b)
            if not (np.all(np.isfinite(fit_a)) and np.all(np.isfinite(fit_b))):
                raise EvolutionError(f"non-finite fitness at generation {g}; nothing of it was archived "
                                     f"(the run can be resumed from generation {writers[0].latest_step() or 0})")
            rate = config.ga.mutation_rate
            elites_a, fit_a, pops_a = map(np.asarray, _next_generation(pops_a, fit_a, keys[:, 1], sigma, rate, E))
            if config.ga.structure == "one_population":  # B is A: one population, bred once
                elites_b, fit_b, pops_b = elites_a, fit_a, pops_a
            else:  # same_genome: equal fitness ranks both halves alike, so a child's halves share their parent
                elites_b, fit_b, pops_b = map(np.asarray, _next_generation(pops_b, fit_b, keys[:, 2], sigma, rate, E))
            metrics = []
            for i, chunk in enumerate(chunks):
                metrics.append(generation_metrics(jax.tree.map(lambda x: np.asarray(x)[i], ev), sigma))
                chunk.append(dict(generation=np.int64(g), elites_a=elites_a[i], elites_b=elites_b[i],
                                  fitness_a=fit_a[i], fitness_b=fit_b[i], metrics=metrics[-1]))
            g += 1
            stop.requested = distributed.stop_requested(stop.requested)
            if g % every == 0 or g == total or stop.requested:
                save(g)
            bar.update(1)
            mean = lambda name: np.mean([m[name] for m in metrics])  # over the runs of this call
            bar.set_postfix(fA=f"{mean('best_fitness_a'):.3f}", fB=f"{mean('best_fitness_b'):.3f}",
                            tpA=f"{mean('turn_performance_a'):.3f}", tpB=f"{mean('turn_performance_b'):.3f}",
                            refresh=False)
            if stop.requested and g < total:
                interrupted = True
                break
    bar.close()
    return [EvolutionResult(out, g, interrupted, evaluator.traces) for out in outs]


def _progress_bar(start: int, total: int, enabled: bool):
    from tqdm import tqdm

    return tqdm(total=total, initial=start, unit="gen", disable=not enabled, file=sys.stderr, dynamic_ncols=True,
                desc="evolve")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit code 2, as for every other bad input
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}")
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {value}")
    return value


def _positive_int(text: str) -> int:
    value = _non_negative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, got {value}")
    return value


def _seed_list(text: str) -> list[int]:
    seeds = []
    for part in text.split(","):
        low, _, high = part.partition("-")
        try:
            first, last = int(low), int(high or low)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected seeds like 0-7 or 0,3,5, got {text!r}")
        if first < 0 or last < first:
            raise argparse.ArgumentTypeError(f"expected seeds like 0-7 or 0,3,5, got {text!r}")
        seeds.extend(range(first, last + 1))
    if len(set(seeds)) != len(seeds):
        raise argparse.ArgumentTypeError(f"seed listed twice in {text!r}")
    return seeds


def parser() -> argparse.ArgumentParser:
    defaults = Config().ga
    p = _Parser(prog="evolve.py", description="Co-evolve two populations of turn-taking agents "
                "(Iizuka & Ikegami 2004) and archive every generation's elites.")
    seed = p.add_mutually_exclusive_group()
    seed.add_argument("--seed", type=_non_negative_int, default=None, help="run seed (default 0)")
    seed.add_argument("--seeds", type=_seed_list, default=None,
                      help="several independent runs in one program, e.g. 0-7 or 0,3,5: each writes "
                           "OUT/seed<N> (OUT defaults to checkpoints), exactly as a single-seed run would")
    p.add_argument("--generations", type=_positive_int, default=None,
                   help=f"total generations of the run (default: the config's, {defaults.generations})")
    p.add_argument("--out", type=Path, default=None,
                   help="run folder (default checkpoints/seed<SEED>); with --seeds, the folder of the runs' folders")
    p.add_argument("--resume", action="store_true", help="continue the run in --out where it stopped")
    p.add_argument("--config", type=Path, default=None, help="JSON config file (keys as in config.json of a run)")
    p.add_argument("--checkpoint-every", type=_positive_int, default=None,
                   help=f"generations per archive step (default {defaults.checkpoint_every})")
    p.add_argument("--integrator", choices=("rk4", "exact"), default=None,
                   help="vehicle integrator: the closed form of eqs. (1)-(2) (default) or the paper's RK4 (about 5x slower)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    multi = p.add_argument_group("several processes, one run (jax.distributed; see README)")
    multi.add_argument("--coordinator", default=None, metavar="HOST:PORT",
                       help="address of process 0's coordinator, e.g. 127.0.0.1:12355")
    multi.add_argument("--num-processes", type=_positive_int, default=None, help="how many processes share the run")
    multi.add_argument("--process-id", type=_non_negative_int, default=None, help="this process's index (0 writes)")
    return p


def _start_distributed(args) -> None:
    given = [x is not None for x in (args.coordinator, args.num_processes, args.process_id)]
    if not any(given):
        return
    if not all(given):
        raise ConfigError("--coordinator, --num-processes and --process-id go together; give all three")
    if args.process_id >= args.num_processes:
        raise ConfigError(f"--process-id {args.process_id} must be below --num-processes {args.num_processes}")
    host, _, port = args.coordinator.rpartition(":")
    if not host or not port.isdigit():
        raise ConfigError(f"--coordinator must be HOST:PORT, got {args.coordinator!r}")
    distributed.initialize(args.coordinator, args.num_processes, args.process_id)


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        _start_distributed(args)
        config = Config.load(args.config) if args.config is not None else None
        if args.seeds is not None:
            seeds = args.seeds
            outs = [(args.out or Path("checkpoints")) / f"seed{s}" for s in seeds]
        else:
            seeds = [args.seed]
            outs = [args.out if args.out is not None else Path("checkpoints") / f"seed{args.seed or 0}"]
        results = evolve_many(outs, config, seeds, args.resume, args.generations, args.checkpoint_every,
                              args.integrator, progress=not args.no_progress)
    except (ConfigError, ArchiveError) as err:
        print(f"evolve.py: error: {err}", file=sys.stderr)
        return 2
    except EvolutionError as err:
        print(f"evolve.py: error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("\nevolve.py: stopped at once; resume with --resume (work since the last step is recomputed)",
              file=sys.stderr)
        return 130
    where = ", ".join(str(r.path) for r in results)
    again = f"--seeds {','.join(map(str, seeds))}" + (f" --out {args.out}" if args.out else "") \
        if args.seeds is not None else f"--out {results[0].path}"
    if results[0].interrupted:
        print(f"interrupted after {results[0].generations} generations; results in {where} "
              f"(continue with: python scripts/evolve.py --resume {again})")
        return 130
    print(f"{results[0].generations} generations; results in {where} "
          f"(load with tt_jax.archive.open_run({str(results[0].path)!r}))")
    return 0


if __name__ == "__main__":
    sys.exit(main())
