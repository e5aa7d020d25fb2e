"""The run folder: config, metrics log, and an orbax CheckpointManager holding elites and the resume state.

    RUN/run.json        format, version, engine, seed, genome size, and the machines that computed it (computed_on)
    RUN/config.json     the config the run was made with
    RUN/metrics.jsonl   one line of metrics per generation (pandas.read_json(path, lines=True))
    RUN/steps/<N>/      one orbax step after N generations: the populations to resume from, plus the elites,
                        fitness and metrics of every generation since the previous step

Steps fall every `checkpoint_every` generations (and where a run was stopped), so every generation's elites are
kept while the file count stays small. A crash loses at most the generations since the last step, which a
resume recomputes identically; metrics.jsonl is rewritten from the steps whenever it disagrees with them.
"""

from __future__ import annotations

import bisect
import contextlib
import fcntl
import io
import json
import logging
import threading
import os
import sys
from pathlib import Path

import jax
import numpy as np

from tt_jax import cpu_isa
from tt_jax.config import Sections
from tt_jax.run import export
from tt_jax.run.files import (  # noqa: F401  (the plain files' readers, re-exported: importable from here)
    FORMAT, METRICS, VERSION, ArchiveError, is_run, read_config, read_manifest, read_metrics, write_atomic)

# What a generation computes, beyond the config: 2 is the counter-based sensor noise
# (tt_jax/turn_taking/model/noise.py) and the elementwise network sums. Runs without the field were made by engine 1
# (threefry noise): they open and are analysed as before, but are not resumed, since their continuation would not
# be the archive they would have had.
ENGINE = 2
STEPS = "steps"


class OrbaxChatter(logging.Filter):
    """Drops what orbax logs through absl below ERROR (every save at INFO; "read only" warnings whenever a run is
    opened for reading), and passes everything else: attached to absl's logger only while tt-jax calls orbax
    (`quiet_orbax`), so that importing tt-jax leaves the process's logging as it was."""

    def filter(self, record: logging.LogRecord) -> bool:  # absl's records all name absl's own file, not orbax's
        return record.levelno >= logging.ERROR


@contextlib.contextmanager
def quiet_orbax():
    logger, chatter = logging.getLogger("absl"), OrbaxChatter()
    logger.addFilter(chatter)
    try:
        yield
    finally:
        logger.removeFilter(chatter)


def _ocp():
    import orbax.checkpoint as ocp  # imported late: it is slow to import and only the archive needs it

    return ocp


def _manager(path: Path, read_only: bool):
    ocp = _ocp()
    extra = {}
    if jax.process_count() > 1:  # several processes share the run, but only this one reads or writes here
        me = jax.process_index()
        extra["multiprocessing_options"] = ocp.options.MultiprocessingOptions(primary_host=me, active_processes={me})
    with quiet_orbax():
        options = ocp.CheckpointManagerOptions(
            max_to_keep=None, create=not read_only, read_only=read_only, enable_async_checkpointing=False, **extra
        )
        return ocp.CheckpointManager(path.absolute() / STEPS, options=options)  # orbax needs an absolute path


def computed_on() -> dict:
    """What a resumed run must run on to stay bitwise equal to an uninterrupted one: XLA compiles the same
    program to different arithmetic for another platform or device, and JAX versions change the compiled code.
    (The number of devices and processes does not matter: see tt_jax.turn_taking.batch.evaluate.)"""
    device = jax.devices()[0]
    machine = dict(platform=device.platform, device_kind=device.device_kind, jax=jax.__version__)
    if device.platform == "cpu":  # XLA compiles for an instruction set (tt_jax.CPU_ISA)
        machine["cpu_isa"] = cpu_isa()
    return machine


def _describe(machine: dict) -> str:
    isa = f", instruction set {machine['cpu_isa']}" if "cpu_isa" in machine else ""
    return f"{machine.get('platform')} ({machine.get('device_kind')}, jax {machine.get('jax')}{isa})"


def _same_machine(before: dict, here: dict) -> bool:
    """Equal on every field both records hold (runs made before a field was recorded lack it)."""
    return all(before[k] == here[k] for k in before.keys() & here.keys() if k != "from_generation")


def _write_manifest(path: Path, manifest: dict) -> None:
    write_atomic(path / "run.json", json.dumps(manifest, indent=2) + "\n")


class _Held(logging.Handler):
    def __init__(self):
        super().__init__()
        self.records = []

    def emit(self, record):
        self.records.append(record)


class _Sink(io.StringIO):
    """What stands in for sys.stderr while a save runs: it keeps what is written, and the terminal it replaced."""

    def __init__(self, terminal):
        super().__init__()
        self.terminal = terminal


def terminal():
    """Where a one-line message goes: sys.stderr, or the terminal a held save's output stands in for."""
    return getattr(sys.stderr, "terminal", sys.stderr)


@contextlib.contextmanager
def held_output(name: str = "absl"):
    """Hold the `name` logger's records and what is written to sys.stderr while a save runs, and always put both
    back. A failed write in orbax's background threads is logged through absl, with its traceback, and
    tensorstore's pending callbacks print tracebacks about orbax's closed event loop, all before the failure
    reaches the writer, which reports it in one line (a full disk: tt_jax.cli.args). So: when the save succeeds,
    what was held is passed on as usual; when it fails, it is dropped, and what orbax's threads and tensorstore's
    callbacks print of the same failure afterwards is dropped too (`_quiet_aftermath`)."""
    logger = logging.getLogger(name)
    hold, before = _Held(), (logger.handlers[:], logger.propagate)
    logger.handlers[:], logger.propagate = [hold], False
    stderr = sys.stderr
    sys.stderr = sink = _Sink(stderr)
    failed = False
    try:
        yield
    except BaseException:
        failed = True
        raise
    finally:
        logger.handlers[:], logger.propagate = before
        sys.stderr = stderr
        if failed:
            _quiet_aftermath(name)
        else:
            stderr.write(sink.getvalue())
            for record in hold.records:
                logger.handle(record)


NOISY = ("orbax", "tensorstore", "asyncio", "concurrent")  # where an aborted save's late tracebacks come from


def _from_orbax(tb) -> bool:
    while tb is not None:
        if any(part in tb.tb_frame.f_code.co_filename for part in NOISY):
            return True
        tb = tb.tb_next
    return False


class _Aftermath(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:  # absl's records of orbax's still-failing threads
        return False


def _quiet_aftermath(name: str) -> None:
    """After a failed save, the failure is reported in one line; orbax's threads, asyncio and tensorstore's
    pending callbacks go on reporting it, with tracebacks, until the interpreter ends. Those, and only those, are
    dropped: `name`'s records (absl: orbax alone logs through it), and the uncaught thread exceptions
    (threading.excepthook) and unraisable exceptions (sys.unraisablehook) whose traceback runs through orbax,
    tensorstore or asyncio. Everything else still reaches the original hooks."""
    if getattr(_quiet_aftermath, "done", False):
        return
    _quiet_aftermath.done = True
    logging.getLogger(name).addFilter(_Aftermath())
    logging.getLogger("asyncio").addFilter(_Aftermath())
    thread_hook, unraisable_hook = threading.excepthook, sys.unraisablehook

    def thread_quiet(args):
        if not _from_orbax(args.exc_traceback):
            thread_hook(args)

    def unraisable_quiet(unraisable):
        if not (_from_orbax(unraisable.exc_traceback) or any(
                part in repr(unraisable.object) for part in NOISY)):
            unraisable_hook(unraisable)

    threading.excepthook, sys.unraisablehook = thread_quiet, unraisable_quiet


class RunLock:
    """An exclusive lock on a run folder while a process writes it. flock is released by the kernel when the
    holder dies, so a killed run never leaves the folder locked."""

    def __init__(self, path: Path):
        self.path = Path(path) / ".lock"
        self._handle = None

    def acquire(self) -> "RunLock":
        handle = open(self.path, "a")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.close()
            raise _busy(self.path.parent)
        self._handle = handle
        return self

    def release(self) -> None:
        if self._handle is not None:
            fcntl.flock(self._handle, fcntl.LOCK_UN)
            self._handle.close()
            self._handle = None


def probe_lock(path: Path) -> None:
    """Raise ArchiveError if another process holds the run's lock; create nothing. The probe takes a shared
    lock: it conflicts with a writer's exclusive one but not with another probe, so the processes of one
    distributed run, each checking the folder at the same moment, do not take each other for a writer."""
    lock = Path(path) / ".lock"
    if not lock.exists():
        return
    with open(lock) as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            raise _busy(path)
        fcntl.flock(handle, fcntl.LOCK_UN)


def _busy(path: Path) -> ArchiveError:
    return ArchiveError(f"{path} is being written by another process; wait for it or use another --out")


class Writer:
    """Appends generations to a run folder. Construct with `create` (new run) or `resume` (existing run)."""

    def __init__(self, path: Path, config: Sections, seed: int):
        self.path, self.config, self.seed = Path(path), config, seed
        self._manager = _manager(self.path, read_only=False)

    @classmethod
    def create(cls, path: Path, config: Sections, seed: int, genome_size: int, plan: dict | None = None) -> "Writer":
        """`plan`: {"plan": path, "plan_sha256": hash} of the registered study plan the run starts under."""
        path.mkdir(parents=True, exist_ok=True)
        write_atomic(path / "config.json", config.to_json() + "\n")
        manifest = dict(format=FORMAT, version=VERSION, engine=ENGINE, seed=seed, genome_size=genome_size,
                        computed_on=[dict(from_generation=0, **computed_on())], **(plan or {}))
        _write_manifest(path, manifest)
        return cls(path, config, seed)

    def record_machine(self, start: int, warn) -> None:
        """On resume at generation `start`: if this machine computes differently from the one before (another
        platform, device kind, JAX version or CPU instruction set), say so in one line and record it in run.json's
        computed_on."""
        manifest = read_manifest(self.path)
        history = manifest.get("computed_on", [])  # absent in runs made before it was recorded
        here = computed_on()
        if history and _same_machine(history[-1], here):
            return
        if start == 0:  # nothing computed yet: the run is this machine's from the start
            history = []
        elif history:
            before = history[-1]
            warn(f"warning: generations 0-{start - 1} were computed on {_describe(before)}, the rest will be on "
                 f"{_describe(here)}; their arithmetic differs in the last bits, so this run will not be bitwise "
                 f"equal to one computed on a single machine (run.json's computed_on records the change)")
        manifest["computed_on"] = history + [dict(from_generation=start, **here)]
        _write_manifest(self.path, manifest)

    def latest_step(self) -> int | None:
        return self._manager.latest_step()

    def drop_unreadable_steps(self, warn) -> None:
        """Set aside newest steps that cannot be read (cut short or damaged by a crash), so the run resumes from
        the newest intact one and recomputes the rest. Nothing is deleted: a bad step is renamed
        `<N>.unreadable` (orbax then ignores it), and `warn` gets one line for each."""
        steps = list(self._manager.all_steps())
        while steps:
            step = steps[-1]
            previous = steps[-2] if len(steps) > 1 else 0
            try:
                item = _restore(self._manager, step, self.path)
                _check_step(item, step, previous)
                return
            except ArchiveError as err:
                target = self.path / STEPS / f"{step}.unreadable"
                n = 1
                while target.exists():
                    target, n = self.path / STEPS / f"{step}.unreadable{n}", n + 1
                os.replace(self.path / STEPS / str(step), target)
                warn(f"warning: {err}; set aside as {target.name}, resuming from generation {previous}")
                self._manager.reload()
                steps.pop()

    def restore(self, step: int) -> dict:
        return _restore(self._manager, step, self.path)

    def save(self, step: int, resume: dict, chunk: dict) -> None:
        """Write step `step` (generations completed) and then its metrics lines."""
        ocp = _ocp()
        with held_output(), quiet_orbax():
            try:
                self._manager.save(step, args=ocp.args.StandardSave(dict(resume=resume, chunk=chunk)))
                self._manager.wait_until_finished()
            except BaseException:
                self._settle()  # orbax's threads finish failing while their output is held
                raise
        with open(self.path / METRICS, "a") as handle:
            handle.write(_metrics_lines(chunk))

    def sync_metrics(self) -> None:
        """Make metrics.jsonl hold exactly one line per archived generation, rebuilding it from the steps if a
        crash left it short (lines past the last step are dropped: the resume recomputes them identically)."""
        steps = self._manager.all_steps()
        count = steps[-1] if steps else 0
        path = self.path / METRICS
        lines = path.read_text().splitlines(keepends=True) if path.exists() else []
        if lines and not lines[-1].endswith("\n"):
            lines.pop()  # a line cut short by a crash
        if len(lines) == count and path.exists() and path.read_text().count("\n") == count:
            return
        if len(lines) > count:
            text = "".join(lines[:count])
        else:
            text = "".join(_metrics_lines(_restore(self._manager, s, self.path)["chunk"]) for s in steps)
        write_atomic(path, text)

    def update_config(self, config: Sections) -> None:
        """Record run-control changes on resume (generations, checkpoint_every); the model is unchanged."""
        write_atomic(self.path / "config.json", config.to_json() + "\n")
        self.config = config

    def _settle(self) -> None:
        try:
            self._manager.close()
        except Exception:  # the same failure again: the save's own error is the one reported
            pass

    def close(self) -> None:
        self._manager.close()


def _restore(manager, step: int, path: Path) -> dict:
    ocp = _ocp()
    try:
        with quiet_orbax():
            return manager.restore(step, args=ocp.args.StandardRestore())
    except Exception as err:  # orbax raises many types for a damaged step; all mean the same to the user
        raise ArchiveError(f"step {step} of {path} is unreadable ({type(err).__name__}); the checkpoint is corrupt")


def _check_step(item: dict, step: int, previous: int) -> None:
    """A restored step must hold the generations previous..step-1 in order."""
    generations = np.asarray(item["chunk"]["generation"]).tolist()
    if generations != list(range(previous, step)):
        raise ArchiveError(f"step {step} holds generations {generations[:1]}..{generations[-1:]}, "
                           f"not {previous}..{step - 1}; the checkpoint is corrupt")


def _metrics_lines(chunk: dict) -> str:
    names = sorted(chunk["metrics"])
    rows = []
    for i, generation in enumerate(np.asarray(chunk["generation"]).tolist()):
        row = {"generation": int(generation)}
        row.update({name: float(np.asarray(chunk["metrics"][name])[i]) for name in names})
        rows.append(json.dumps(row) + "\n")
    return "".join(rows)


class Run:
    """A run folder opened for analysis. Use `open_run(path)`."""

    def __init__(self, path: Path):
        self.path = Path(path)
        if not self.path.is_dir():
            raise ArchiveError(f"run folder {self.path} does not exist; pass the --out folder of tt-jax evolve")
        if not is_run(self.path):
            raise ArchiveError(
                f"{self.path} holds no tt-jax run (no run.json); pass the --out folder of tt-jax evolve"
            )
        manifest = read_manifest(self.path)
        self.seed = int(manifest["seed"])
        self.config = read_config(self.path)
        self._manager = _manager(self.path, read_only=True)
        self.steps = list(self._manager.all_steps())
        self.generations = np.arange(self.steps[-1] if self.steps else 0)
        self._cache: tuple[int, dict] | None = None

    def check_generation(self, generation: int) -> None:
        if not 0 <= int(generation) < len(self.generations):
            raise ArchiveError(
                f"generation {generation} is not archived in {self.path}; archived generations are "
                f"0..{len(self.generations) - 1}"
                if len(self.generations)
                else f"{self.path} has no archived generation yet"
            )

    def _chunk(self, generation: int) -> tuple[dict, int]:
        generation = int(generation)
        self.check_generation(generation)
        index = bisect.bisect_right(self.steps, generation)
        step = self.steps[index]
        if self._cache is None or self._cache[0] != step:
            item = _restore(self._manager, step, self.path)
            _check_step(item, step, self.steps[index - 1] if index else 0)
            self._cache = (step, item["chunk"])
        chunk = self._cache[1]
        return chunk, generation - int(np.asarray(chunk["generation"])[0])

    # A run folder holds everything of every archived generation; an export (tt_jax.run.export) keeps the elites
    # more sparsely than the best pair, so an analysis asks which generations hold what, the same way of both.
    @property
    def elite_generations(self) -> np.ndarray:
        """The generations whose elites and fitness values are all archived: every one."""
        return self.generations

    @property
    def best_pair_generations(self) -> np.ndarray:
        return self.generations

    def check_elites(self, generation: int) -> None:
        self.check_generation(generation)

    def elites(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """The E best genomes of populations A and B at `generation`, best first: ([E, D], [E, D])."""
        chunk, i = self._chunk(generation)
        return np.asarray(chunk["elites_a"][i]), np.asarray(chunk["elites_b"][i])

    def fitness(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """Fitness of all P agents of A and of B at `generation`, best first (the first E are the elites')."""
        chunk, i = self._chunk(generation)
        return np.asarray(chunk["fitness_a"][i]), np.asarray(chunk["fitness_b"][i])

    def best_pair(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """The best genome of A and of B at `generation`: ([D], [D])."""
        a, b = self.elites(generation)
        return a[0], b[0]

    def best_fitness(self, generation: int) -> tuple[float, float]:
        """The best fitness of A and of B at `generation`."""
        fa, fb = self.fitness(generation)
        return float(fa[0]), float(fb[0])

    def history(self) -> dict[str, np.ndarray]:
        """Per-generation metrics as arrays, one entry per archived generation (a metrics.jsonl shorter than
        the steps, which a crash can leave and a resume rebuilds, is refused, not read as a shorter run)."""
        history = read_metrics(self.path, len(self.generations))
        if len(history["generation"]) != len(self.generations):
            raise ArchiveError(f"{self.path}/{METRICS} holds {len(history['generation'])} generations' lines for the "
                               f"{len(self.generations)} archived generations; if it is being written, open it again "
                               f"in a moment, else tt-jax evolve --resume --out {self.path} rebuilds it")
        return history

    def population(self) -> tuple[np.ndarray, np.ndarray]:
        """The populations the run would evaluate next (its resume state)."""
        if not self.steps:
            raise ArchiveError(f"{self.path} has no archived generation yet")
        resume = _restore(self._manager, self.steps[-1], self.path)["resume"]
        return np.asarray(resume["pop_a"]), np.asarray(resume["pop_b"])


def open_run(path):
    """Open a run folder written by tt-jax evolve (see `Run`), or its export written by tt-jax export
    (see `tt_jax.run.export.Export`, which answers the same questions for the generations it keeps)."""
    return export.Export(Path(path)) if export.is_export(path) else Run(Path(path))
