"""The host loop of a run: evaluate, let the GA step (`tt_jax.ga.tell`), archive, report and handle signals.

The loop owns only I/O: the GA state and its pure step live in `tt_jax.ga`, the games in the config's task (compiled
by `tt_jax.run.evaluator`), the run folder in `tt_jax.run.archive`, the command line in `tt_jax.cli.evolve`.
Progress goes to an optional `on_generation(done, total, metrics)` callback (brax's `progress_fn`): the command
line passes a tqdm bar.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
from pathlib import Path
from typing import Callable, NamedTuple

import jax
import numpy as np

import tt_jax

from tt_jax import ga, tasks
from tt_jax.config import ConfigError, Sections
from tt_jax.run import archive, distributed
from tt_jax.run.archive import ArchiveError
from tt_jax.run.files import PROGRESS, write_atomic
from tt_jax.run.evaluator import Evaluator

# Run control: may change when a run is resumed, since they do not change what a generation computes.
RUN_CONTROL = ("generations", "checkpoint_every")

# on_generation(generations done, total, the metrics of the generation just done, one dict per run)
OnGeneration = Callable[[int, int, list], None]


class EvolutionError(RuntimeError):
    """The run cannot go on (e.g. a non-finite fitness); nothing of the failing generation is archived."""


class EvolutionResult(NamedTuple):
    path: Path
    generations: int  # generations archived
    interrupted: bool
    evaluator_traces: int  # how often the evaluation was traced by JAX in this process (1 when all is well)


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


def _model_part(config: Sections) -> dict:
    data = config.to_dict()
    for name in RUN_CONTROL:
        data["ga"].pop(name)
    return data


def open_for_writing(out: Path, config: Sections | None, seed: int | None, resume: bool, overrides: dict,
                     plan: dict | None = None):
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
        if plan is not None and manifest.get("plan_sha256") != plan["plan_sha256"]:
            raise ArchiveError(f"--plan: the run in {out} was not started under the plan {plan['plan']} "
                               f"({plan['plan_sha256'][:12]}...; the run records "
                               f"{str(manifest.get('plan_sha256'))[:12]}...); a study's runs start after its plan is "
                               f"registered: start this seed anew in another --out")
        config, seed = requested, int(manifest["seed"])
    else:
        if archive.is_run(out):
            raise ArchiveError(f"{out} already holds a run; pass --resume to continue it, or choose another --out")
        if out.exists() and (not out.is_dir() or any(out.iterdir())):
            raise ArchiveError(f"{out} exists and is not an empty folder; choose another --out")
        config, seed = (config or tasks.TURN_TAKING.config_class()).replace(**overrides), 0 if seed is None else seed
    archive.probe_lock(out)
    return config, seed


def evolve(out, *, config: Sections | None = None, seed: int | None = None, resume: bool = False,
           generations: int | None = None, checkpoint_every: int | None = None, integrator: str | None = None,
           on_generation: OnGeneration | None = None) -> EvolutionResult:
    """Evolve (or continue) the run in folder `out` up to `generations` generations."""
    return evolve_many([out], config=config, seeds=[seed], resume=resume, generations=generations,
                       checkpoint_every=checkpoint_every, integrator=integrator, on_generation=on_generation)[0]


def evolve_many(outs, *, config: Sections | None = None, seeds=None, resume: bool = False,
                generations: int | None = None, checkpoint_every: int | None = None, integrator: str | None = None,
                on_generation: OnGeneration | None = None, plan: dict | None = None) -> list[EvolutionResult]:
    """Evolve several independent runs (one folder and seed each) in the same compiled calls: their populations
    are stacked on a leading axis, and each folder ends up as a single-seed run with that seed writes it.
    `plan` ({"plan": its path, "plan_sha256": its hash}): the registered plan of the study the runs belong to,
    recorded in each new run's run.json and required of each resumed one. JAX is set up as the commands set it
    (`tt_jax.reproducible()`), or, where a JAX computation ran first, run.json records what XLA compiled for."""
    tt_jax.reproducible()
    outs = [Path(o) for o in outs]
    seeds = list(seeds) if seeds is not None else [None] * len(outs)
    if len(set(outs)) != len(outs):
        raise ArchiveError("two runs of one call share a folder; give each seed its own --out")
    overrides = {}
    run_control = {
        k: v for k, v in (("generations", generations), ("checkpoint_every", checkpoint_every)) if v is not None
    }
    if run_control:
        overrides["ga"] = run_control
    if integrator is not None:
        overrides["vehicle"] = {"integrator": integrator}
    opened = [open_for_writing(out, config, seed, resume, overrides, plan) for out, seed in zip(outs, seeds)]
    configs = [c for c, _ in opened]
    if any(c != configs[0] for c in configs[1:]):
        raise ConfigError("runs resumed together must have the same config; resume them one at a time")
    config, seeds = configs[0], [s for _, s in opened]
    distributed.barrier("tt_jax: checked")  # every process checked the folders before process 0 writes
    task = tasks.of(config)
    D = task.genome_size(config)
    locks, writers = [], []
    try:
        for out, seed in zip(outs, seeds) if distributed.is_writer() else ():
            out.mkdir(parents=True, exist_ok=True)
            locks.append(archive.RunLock(out).acquire())
            if resume:
                writers.append(archive.Writer(out, config, seed))
                writers[-1].update_config(config)
            else:
                writers.append(archive.Writer.create(out, config, seed, D, plan))
        with jax.enable_x64(task.x64):  # the task's precision for everything the run computes
            return _loop(writers, outs, config, seeds, task, on_generation)
    finally:
        for writer in writers:
            writer.close()
        for lock in locks:
            lock.release()


def _start(writers: list[archive.Writer], config: Sections, seeds: list[int], task) -> ga.GAState:
    """The GA state to go on from: the writer's newest intact step (sent to every process), or generation 0."""
    def warn(line):
        print(f"tt-jax evolve: {line}", file=sys.stderr)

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
        state = ga.init(
            seeds, config, start, [np.stack([np.asarray(r[k]) for r in resumed]) for k in ("pop_a", "pop_b")], task=task
        )
    else:
        state = ga.init(seeds, config, task=task)
    start, pops_a, pops_b = distributed.from_writer((np.int64(state.generation), state.pops_a, state.pops_b))
    return state._replace(generation=int(start), pops_a=pops_a, pops_b=pops_b)


def _loop(writers: list[archive.Writer], outs: list[Path], config: Sections, seeds: list[int], task,
          on_generation: OnGeneration | None) -> list[EvolutionResult]:
    """The generations. `writers` is empty on every process but the writer (see tt_jax.run.distributed)."""
    state = _start(writers, config, seeds, task)
    saved = state.generation  # the newest archived step, known on every process
    total, every = config.ga.generations, config.ga.checkpoint_every
    evaluator = Evaluator(config, task=task)
    chunks: list[list[dict]] = [[] for _ in outs]

    def save(step):
        for i, chunk in enumerate(chunks):
            if writers:  # only the writing process has writers
                stacked = {k: np.stack([c[k] for c in chunk]) for k in chunk[0] if k != "metrics"}
                stacked["metrics"] = {k: np.array([c["metrics"][k] for c in chunk]) for k in chunk[0]["metrics"]}
                writers[i].save(step, dict(pop_a=state.pops_a[i], pop_b=state.pops_b[i]), stacked)
            chunk.clear()

    interrupted = False
    with _StopRequest() as stop:
        while state.generation < total:
            keys = ga.generation_keys(state)
            ev = evaluator(state.pops_a, state.pops_b, keys[:, 0])
            state, record = ga.tell(state, keys, ev, config, task)
            if not (np.all(np.isfinite(record.fitness_a)) and np.all(np.isfinite(record.fitness_b))):
                raise EvolutionError(f"non-finite fitness at generation {record.generation}; nothing of it was "
                                     f"archived (the run can be resumed from generation {saved})")
            for i, chunk in enumerate(chunks):
                chunk.append(dict(generation=np.int64(record.generation), elites_a=record.elites_a[i],
                                  elites_b=record.elites_b[i], fitness_a=record.fitness_a[i],
                                  fitness_b=record.fitness_b[i], metrics=record.metrics[i]))
            g = state.generation
            for writer in writers:  # where a run stands between saves, for a status read without JAX
                write_atomic(writer.path / PROGRESS, json.dumps(dict(generation=int(g), generations=int(total))))
            stop.requested = distributed.stop_requested(stop.requested)
            if g % every == 0 or g == total or stop.requested:
                save(g)
                saved = g
            if on_generation is not None:
                on_generation(g, total, record.metrics)
            if stop.requested and g < total:
                interrupted = True
                break
    return [EvolutionResult(out, state.generation, interrupted, evaluator.traces) for out in outs]
