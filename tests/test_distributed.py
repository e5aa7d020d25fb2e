"""Several processes, one run: two processes on this machine (CPU collectives over gloo) share each
generation's games; process 0 alone writes, and the archive equals a single process's, also after a resume.
Every run here is on the CPU (JAX_PLATFORMS=cpu), so that the comparison holds on a machine with a GPU too."""

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

from conftest import tiny_config
from test_archive import contents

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
