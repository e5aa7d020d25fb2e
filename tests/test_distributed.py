"""Several processes, one run: two processes on this machine (CPU collectives over gloo) share each
generation's games; process 0 alone writes, and the archive equals a single process's, also after a resume.
Every run here is on the CPU (JAX_PLATFORMS=cpu), so that the comparison holds on a machine with a GPU too."""

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tt_jax.run import archive

from conftest import tiny_config
from test_archive import contents

pytestmark = pytest.mark.slow  # subprocesses: `pytest -m "not slow"` skips them while developing

ROOT = Path(__file__).resolve().parents[1]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def evolve_command(out: Path, config: Path, *extra) -> list[str]:
    return [sys.executable, str(ROOT / "scripts" / "evolve.py"), "--config", str(config), "--out", str(out),
            "--seed", "3", "--no-progress", *extra]


def run_two_processes(out: Path, config: Path, *extra):
    port = free_port()
    env = dict(os.environ, TT_JAX_CPU_DEVICES="1", JAX_PLATFORMS="cpu", PYTHONUNBUFFERED="1")
    procs = [subprocess.Popen(evolve_command(out, config, *extra, "--coordinator", f"127.0.0.1:{port}",
                                             "--num-processes", "2", "--process-id", str(i)),
                              cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for i in (1, 0)]
    outputs = [p.communicate(timeout=300) for p in procs]
    for p, (stdout, stderr) in zip(procs, outputs):
        assert p.returncode == 0, stderr[-2000:]
    return outputs


def run_one_process(out: Path, config: Path, *extra):
    env = dict(os.environ, JAX_PLATFORMS="cpu")
    subprocess.run(evolve_command(out, config, *extra), cwd=ROOT, env=env, capture_output=True, timeout=300,
                   check=True)


def test_two_processes_write_the_single_process_archive(tmp_path):
    config = tiny_config(generations=6, checkpoint_every=4)
    path = tmp_path / "config.json"
    path.write_text(config.to_json())
    run_two_processes(tmp_path / "multi", path)
    single = tmp_path / "single"
    run_one_process(single, path)
    assert contents(tmp_path / "multi") == contents(single)

    # resumed by two processes, extended to 9 generations: still the single-process archive
    run_two_processes(tmp_path / "multi", path, "--resume", "--generations", "9")
    run_one_process(single, path, "--resume", "--generations", "9")
    assert contents(tmp_path / "multi") == contents(single)
    assert json.loads((tmp_path / "multi" / "config.json").read_text())["ga"]["generations"] == 9


def start_two_processes(out: Path, config: Path, port: int, *extra):
    env = dict(os.environ, TT_JAX_CPU_DEVICES="1", JAX_PLATFORMS="cpu", PYTHONUNBUFFERED="1")
    return {i: subprocess.Popen(evolve_command(out, config, *extra, "--coordinator", f"127.0.0.1:{port}",
                                               "--num-processes", "2", "--process-id", str(i),
                                               "--heartbeat-timeout", "20"),
                                cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            for i in (1, 0)}


def wait_for(condition, what: str, timeout: float, every: float = 0.002, alive: dict | None = None):
    """Wait until condition(); with `alive` ({id: Popen}), fail at once, with its output, where one of those
    processes ended first (a run that stopped early would otherwise look like a slow one)."""
    end = time.monotonic() + timeout
    while not condition():
        for i, p in (alive or {}).items():
            if p.poll() is not None:
                others = [q for q in alive.values() if q is not p]
                for q in others:
                    q.kill()
                out, err = p.communicate()
                pytest.fail(f"process {i} ended (exit code {p.returncode}) before {what}:\n{err[-3000:]}\n"
                            f"{out[-1000:]}")
        assert time.monotonic() < end, f"gave up waiting for {what}"
        time.sleep(every)


@pytest.mark.parametrize("victim", [1, 0])
def test_a_lost_process_stops_the_other_in_one_line_and_the_run_resumes_into_the_uninterrupted_archive(
    victim, tmp_path
):
    """SIGKILL of a worker (process 1), or of the writer (process 0) during an archive save: the survivor ends
    with exit code 3 and one line naming the lost process, the last intact step and the resume command; the
    folder's steps are all complete; resumed (on 2 processes after losing the worker, on 1 after losing the
    writer), the run is the uninterrupted single-process run generation by generation."""
    config = tmp_path / "config.json"
    config.write_text(tiny_config(generations=5000, checkpoint_every=4).to_json())
    out, steps = tmp_path / "multi", tmp_path / "multi" / "steps"
    procs = start_two_processes(out, config, free_port())
    try:
        wait_for(lambda: (steps / "12").exists(), "archive step 12", 300, every=0.05, alive=procs)
        if victim == 0:  # during a save: as soon as orbax's temporary folder of the next step appears
            wait_for(lambda: any(".orbax-checkpoint-tmp" in p.name for p in steps.iterdir()), "a save", 60,
                     alive=procs)
        start = time.monotonic()
        procs[victim].send_signal(signal.SIGKILL)
        _, err = procs[1 - victim].communicate(timeout=180)
        stopped_after = time.monotonic() - start
    finally:
        for p in procs.values():
            p.kill()
            p.wait()
    survivor = procs[1 - victim]
    said = [line for line in err.strip().splitlines() if line.strip()]
    assert survivor.returncode == 3, err[-3000:]
    assert len(said) == 1 and "Traceback" not in err and "Check failure" not in err, err[-3000:]
    newest = max(int(p.name) for p in steps.iterdir() if p.name.isdigit())
    assert f"process {victim} of 2 stopped responding" in said[0], said[0]
    assert f"intact up to generation {newest}" in said[0] and "--resume" in said[0], said[0]
    assert stopped_after < 120  # loose: the heartbeat is 20 s, a margin for a process starved while both compile on
    # two cores (with 5 s, a clean-clone CI run once never reached step 12; wait_for now shows why, if again)
    run = archive.open_run(out)  # every complete step restores
    assert run.generations.tolist() == list(range(newest))
    assert all(run.elites(g)[0].shape[0] == 2 for g in run.generations)

    total = str(newest + 8)
    if victim == 1:
        run_two_processes(out, config, "--resume", "--generations", total)
    else:
        run_one_process(out, config, "--resume", "--generations", total)
    single = tmp_path / "single"
    run_one_process(single, config, "--generations", total)
    assert contents(out) == contents(single)
