"""A process of a distributed run under a supervising parent, so that a lost peer ends in one clear line.

When one process of a jax.distributed run dies, the survivors learn it from the coordination service (a
missed heartbeat, or the coordinator's connection gone) and XLA aborts them from C++ (SIGABRT and a native
stack trace): nothing a Python handler can catch. So `evolve.py --coordinator ...` runs the evolution in a
child process and watches it. The child's output is passed through unchanged while it runs; if the child ends
by a signal, the parent says in one line what happened, how far the archive got and how to resume, keeps the
native report out of sight (saved to a file in the system's temp folder, never in the run folder),
and exits with LOST_PROCESS. The child dies with its parent (PR_SET_PDEATHSIG), so killing the process a user
sees kills the whole of that process of the run.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

LOST_PROCESS = 3  # exit code: a process of the run was lost (bad input is 2, a failed run 1, Ctrl-C 130)
WORKER = "TT_JAX_DISTRIBUTED_WORKER"
# where the report of a lost peer begins on stderr: a Python traceback (a collective that failed) or native
# absl/glog error and fatal lines; held back, and shown only if the child then ends by itself (a real bug)
REPORT = re.compile(r"^(Traceback \(most recent call last\)|[EFW]\d{4} |\*\*\* |Fatal Python error|terminate called)")
WARNING = re.compile(r"^W\d{4} ")  # a report that is only warnings is passed on if the child lives on
WARNING_GRACE_S = 3.0


def is_worker() -> bool:
    return os.environ.get(WORKER) == "1"


def die_with_parent() -> None:
    """In the worker: be killed when the supervising parent dies (Linux; elsewhere a no-op)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    libc = ctypes.CDLL("libc.so.6", use_errno=True)
    libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() == 1:  # the parent was already gone before prctl took effect
        os._exit(LOST_PROCESS)


def newest_step(out: Path) -> int | None:
    """The newest complete archive step in `out` (orbax renames a step into place when it is complete)."""
    steps = out / "steps"
    try:
        numbers = [int(p.name) for p in steps.iterdir() if p.name.isdigit()]
    except OSError:
        return None
    return max(numbers) if numbers else None


def lost_peer(report: str, process_id: int, num_processes: int) -> str:
    """Which process the native report blames, in words."""
    tasks = sorted({int(t) for t in re.findall(r"Task (\d+) heartbeat timeout", report)} - {process_id}) or \
        sorted({int(t) for t in re.findall(r"task[:_ ]?(\d+)", report, re.I)} - {process_id})
    if tasks:
        return f"process {tasks[0]} of {num_processes}"
    if process_id != 0 and re.search(r"coordinat|UNAVAILABLE|Connection|connect", report, re.I):
        return f"process 0 of {num_processes} (the coordinator)"
    return f"another process of the {num_processes}"


def supervise(argv: list[str], outs: list[Path], process_id: int, num_processes: int, resume_command: str) -> int:
    """Run `evolve.py argv` as a child worker; pass its output and exit code through, or explain its death."""
    env = dict(os.environ, **{WORKER: "1"})
    code = "import sys; from tt_jax.cli.evolve import main; sys.exit(main(sys.argv[1:]))"
    child = subprocess.Popen([sys.executable, "-c", code, *argv], env=env, stderr=subprocess.PIPE)
    held: list[bytes] = []  # the report of a lost peer, kept from the first line that looks like one
    lock = threading.Lock()
    since = [0.0]

    def relay():
        for line in iter(child.stderr.readline, b""):
            with lock:
                if held or REPORT.match(line.decode(errors="replace")):
                    since[0] = since[0] if held else time.monotonic()
                    held.append(line)
                else:
                    sys.stderr.buffer.write(line)
                    sys.stderr.flush()

    def release_warnings():
        """Lines held since a warning, with the child still alive a while later: ordinary output after all."""
        with lock:
            if (
                held
                and WARNING.match(held[0].decode(errors="replace"))
                and time.monotonic() - since[0] > WARNING_GRACE_S
                and not any(
                    REPORT.match(x.decode(errors="replace")) and not WARNING.match(x.decode(errors="replace"))
                    for x in held
                )
            ):
                sys.stderr.buffer.write(b"".join(held))
                sys.stderr.flush()
                held.clear()

    reader = threading.Thread(target=relay, daemon=True)
    reader.start()
    previous = {
        signal.SIGTERM: signal.signal(signal.SIGTERM, lambda s, f: child.send_signal(s)),
        signal.SIGINT: signal.signal(signal.SIGINT, signal.SIG_IGN),
    }  # the terminal sends SIGINT to the child too
    try:
        while True:
            try:
                returncode = child.wait(timeout=0.5)
                break
            except subprocess.TimeoutExpired:
                release_warnings()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    reader.join(timeout=5)
    report = b"".join(held).decode(errors="replace")
    if returncode >= 0:  # the child ended by itself: its own message and code stand (held lines were not fatal)
        sys.stderr.write(report)
        return returncode
    saved = Path(tempfile.gettempdir()) / f"tt_jax_process{process_id}_native_report.txt"
    try:
        saved.write_text(report)
        where = f"native report in {saved}"
    except OSError:
        where = "native report not saved"
    steps = [newest_step(out) for out in outs]
    where_runs = str(outs[0]) if len(outs) == 1 else f"{outs[0].parent}/seed*"
    intact = f"no archive step in {where_runs} is complete yet" if None in steps else \
        f"the archive in {where_runs} is intact up to generation {min(steps)}"
    if -returncode in (signal.SIGKILL, signal.SIGTERM) and not held:
        what = f"this process ({process_id} of {num_processes}) was killed ({signal.Signals(-returncode).name})"
    else:
        what = f"{lost_peer(report, process_id, num_processes)} stopped responding"
    print(f"tt-jax evolve: {what}; {intact}; resume with: {resume_command} ({where})", file=sys.stderr)
    return LOST_PROCESS
