"""The argument layer every command line shares: a parser whose errors are one line, argument types, and the
one decorator that turns tt-jax's errors into one line and an exit code (2 for bad input)."""

from __future__ import annotations

import argparse
import contextlib
import errno
import functools
import os
import sys
import tempfile
from pathlib import Path
from typing import Callable

import numpy as np

from tt_jax.config import ConfigError
from tt_jax.run.archive import ArchiveError, terminal
from tt_jax.run.evolve import EvolutionError


class _Lines(argparse.HelpFormatter):
    """argparse's formatter, wrapping each line of a text apart, so that the epilog keeps its lines."""

    def _fill_text(self, text, width, indent):
        return "\n".join(super(_Lines, self)._fill_text(line, width, indent) for line in text.splitlines())


class Parser(argparse.ArgumentParser):
    """Every command's parser. `writes` (what the command writes, and where) and `takes` (how long, per unit, as
    measured on the project's 2-core CPU machine) end its --help, so that a user knows both before starting."""

    def __init__(self, *args, writes: str, takes: str, out_is_file: bool = False, **kwargs):
        super().__init__(*args, epilog=f"writes: {writes}\ntakes: {takes}", formatter_class=_Lines, **kwargs)
        self.out_is_file = out_is_file

    def error(self, message):  # one line and exit code 2, as for every other bad input
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")

    def parse_args(self, args=None, namespace=None):
        """The arguments, and --out tried for writing before anything is computed: a command that would measure
        for minutes and then fail to write its result says so at once, in one line (FILE_ERROR, or DISK_FULL)."""
        parsed = super().parse_args(args, namespace)
        out = getattr(parsed, "out", None)
        if out is not None:
            try:
                out = Path(out)  # a file (this command's kind, or one already there) is tried in its folder
                try_writing(out.parent if self.out_is_file or out.is_file() else out)
            except OSError as err:
                code = DISK_FULL if err.errno in FULL else FILE_ERROR
                self.exit(code, f"{self.prog}: error: --out {out}: {err.strerror or err} ({err.filename}); nothing "
                                f"was computed or written: choose a folder this user can write\n")
        return parsed


def try_writing(folder: Path) -> None:
    """Create `folder` (and its missing parents) and a file in it, then remove all of them again: an OSError
    here is what writing the results would meet. Leaves the disk as it found it."""
    missing = []
    for parent in [folder, *folder.parents]:
        if parent.exists():
            break
        missing.append(parent)
    created = []
    try:
        for path in reversed(missing):
            path.mkdir(exist_ok=True)
            created.append(path)
        handle, name = tempfile.mkstemp(prefix=".tt-jax-writable-", dir=folder)
        os.close(handle)
        os.unlink(name)
    finally:
        for path in reversed(created):
            with contextlib.suppress(OSError):  # another process may have written into it meanwhile
                path.rmdir()


DISK_FULL = 4  # exit code: a write failed because the disk (or the quota) is full; nothing written before is lost
INTERRUPTED = 130  # exit code after Ctrl-C (128 + SIGINT, the shell's convention): the run saved, resumable
FILE_ERROR = 5  # exit code: another OSError on a file or folder (no permission, no such folder, not a folder)
FULL = (errno.ENOSPC, errno.EDQUOT)


def disk_full(err: BaseException) -> OSError | None:
    """The OSError of a full disk or quota in err's chain of causes (orbax and tensorstore wrap the one that
    their writer got), else None."""
    seen = set()
    while err is not None and id(err) not in seen:
        seen.add(id(err))
        if isinstance(err, OSError) and err.errno in FULL:
            return err
        if "No space left on device" in str(err) or "Disk quota exceeded" in str(err):
            return OSError(errno.ENOSPC, "No space left on device", getattr(err, "filename", None))
        err = err.__cause__ or err.__context__
    return None


def guarded(prog: str, interrupted: str | Callable[..., str] | None = None,
            full: str | Callable[..., str] | None = None):
    """A command's function under tt-jax's contract, as a decorator: `@guarded("tt-jax export")` over `def
    command(args) -> int`. A ConfigError or ArchiveError (bad input) is one line on stderr and exit code 2, an
    EvolutionError (the run cannot go on) one line and 1, a full disk one line and DISK_FULL (4), its advice
    `full` where the command says what to do (else: run the command again), any other OSError on a named file
    or folder one line naming it and FILE_ERROR (5); Ctrl-C prints `interrupted` and gives 130 where the
    command says what it means, else it propagates. `interrupted` and `full` are text, or functions of the
    decorated function's arguments that give it (where it names what the options chose)."""
    def decorate(command: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(command)
        def guarded_command(*args, **kwargs) -> int:
            said = lambda text: text(*args, **kwargs) if callable(text) else text
            try:
                return _unless_full(prog, lambda: command(*args, **kwargs), lambda: said(full))
            except (ConfigError, ArchiveError) as err:
                print(f"{prog}: error: {err}", file=terminal())
                return 2
            except EvolutionError as err:
                print(f"{prog}: error: {err}", file=terminal())
                return 1
            except OSError as err:
                if err.filename is None:  # not about a file the user named: a fault of ours, with its traceback
                    raise
                print(f"{prog}: error: {err.strerror or err} ({err.filename}); nothing written before is lost: "
                      f"choose a folder this user can write", file=terminal())
                return FILE_ERROR
            except KeyboardInterrupt:
                if interrupted is None:
                    raise
                print(said(interrupted), file=terminal())
                return INTERRUPTED
        return guarded_command
    return decorate


def _unless_full(prog: str, body: Callable[[], int], advice: Callable[[], str | None]) -> int:
    """body(), or one line and DISK_FULL where it met a full disk (anywhere in the chain of causes)."""
    try:
        return body()
    except Exception as err:
        cause = disk_full(err)
        if cause is None:
            raise
        where = f" writing {cause.filename}" if cause.filename else ""
        what = advice()
        if what is None:
            what = "every file is written whole or not at all, so nothing written before is lost; free space and run " \
                   "the command again"
        print(f"{prog}: {cause.strerror.lower() if cause.strerror else 'no space left on device'}{where}; {what}",
              file=terminal())
        return DISK_FULL


def add_progress(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-progress", action="store_true", help="no progress bar (on stderr: done/total and time left)")


def progress(iterable, total: int, desc: str, enabled: bool = True, unit: str = "it"):
    """tqdm over `iterable` on stderr, done/total with the time left; a log file (a workflow's) keeps its lines."""
    from tqdm import tqdm

    return tqdm(iterable, total=total, desc=desc, unit=unit, file=sys.stderr, disable=not enabled, mininterval=1.0,
                dynamic_ncols=True)


class ProgressBar:
    """The `on_generation` callback of evolve and calibrate: a tqdm bar with the generation and each population's
    best fitness (means over the runs of one call), and its turn performance where the model reports one
    (turn-taking; another model's metrics hold its own names), created at the first report."""

    def __init__(self, enabled: bool):
        self.enabled, self.bar = enabled, None

    def __call__(self, done: int, total: int, metrics: list[dict]) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=done - 1, unit="gen", file=sys.stderr, dynamic_ncols=True,
                            desc="evolve")
        mean = lambda name: sum(m[name] for m in metrics) / len(metrics)
        self.bar.update(1)
        shown = dict(fA="best_fitness_a", fB="best_fitness_b", tpA="turn_performance_a", tpB="turn_performance_b")
        self.bar.set_postfix({k: f"{mean(name):.3f}" for k, name in shown.items() if name in metrics[0]},
                             refresh=False)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _whole_number(text: str, least: int) -> int:
    """`text` as a whole number >= least; the message names the bound the argument checks, whatever the value."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {text!r}")
    if value < least:
        raise argparse.ArgumentTypeError(f"expected a number >= {least}, got {value}")
    return value


def non_negative_int(text: str) -> int:
    return _whole_number(text, 0)


def positive_int(text: str) -> int:
    return _whole_number(text, 1)


def non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}")
    if not np.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return value


def seed_list(text: str) -> list[int]:
    """'0-7', '0,3,5' or a mix: distinct seeds >= 0, read by the one seed parser (tt_jax.study.design), as a
    study's seeds are."""
    from tt_jax.study.design import parse_seeds

    try:
        return list(parse_seeds(text, "seeds"))
    except ConfigError as err:
        raise argparse.ArgumentTypeError(str(err).removeprefix("seeds: ")) from None


def floats(text: str) -> list[float]:
    """'0.01,0.05' or 'A:B:N' (N evenly spaced values from A to B), each finite and >= 0."""
    try:
        if text.count(":") == 2:
            low, high, n = text.split(":")
            values = np.linspace(float(low), float(high), int(n)).tolist()
        else:
            values = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers like 0.01,0.05 or 0:0.3:16, got {text!r}")
    if not values or not all(np.isfinite(values)) or min(values) < 0:
        raise argparse.ArgumentTypeError(f"expected finite numbers >= 0, got {text!r}")
    return values


def ints(text: str) -> list[int]:
    """'100,340': whole numbers >= 0."""
    try:
        values = [int(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected whole numbers like 100,340, got {text!r}")
    if min(values) < 0:
        raise argparse.ArgumentTypeError(f"expected numbers >= 0, got {text!r}")
    return values


def by_seed(paths, runs) -> list[tuple]:
    """(path, run) pairs in increasing seed order: a command over several runs gives the same bytes whatever
    order its runs were listed in (a shell glob's, a directory listing's). Refused where two runs have one seed:
    the seeds are the unit these commands count."""
    seeds = [run.seed for run in runs]
    if len(set(seeds)) != len(seeds):
        raise ArchiveError(f"two runs have the same seed ({sorted(seeds)}); pass one run per seed")
    return sorted(zip(paths, runs), key=lambda pair: pair[1].seed)


def options_record(args) -> dict:
    """The parsed options as JSON-ready values, paths as the user gave them; --no-progress is how the command
    talks, not what it computes, and is left out."""
    def plain(v):
        if isinstance(v, list):
            return [plain(x) for x in v]
        return str(v) if not isinstance(v, (int, float, str, bool, type(None))) else v
    return {k: plain(v) for k, v in vars(args).items() if k != "no_progress"}
