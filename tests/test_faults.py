"""Kill the evolution with SIGKILL at random moments, resume, repeat: the archive ends up as if never killed."""

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

from tt_jax import archive
from tt_jax.evolve import evolve

from conftest import tiny_config
from test_archive import contents

ROOT = Path(__file__).resolve().parents[1]
KILLS = 20


def test_random_sigkills_lose_nothing(tmp_path):
    # long enough games that each generation takes a few tens of ms, and frequent saves, so kills land in them
    config = tiny_config(generations=200, checkpoint_every=5).replace(game={"episode_lengths": [100, 150]})
    evolve(tmp_path / "reference", config, seed=2, progress=False)
    (tmp_path / "config.json").write_text(config.to_json())
    out = tmp_path / "run"
    rng = random.Random(0)
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    start = [sys.executable, str(ROOT / "scripts" / "evolve.py"), "--config", str(tmp_path / "config.json"),
             "--seed", "2", "--out", str(out), "--no-progress"]
    resume = [sys.executable, str(ROOT / "scripts" / "evolve.py"), "--resume", "--out", str(out), "--no-progress"]
    kills, landed, finished, startup = 0, [], False, None
    while kills < KILLS:
        began = time.time()
        proc = subprocess.Popen(resume if (out / "run.json").exists() else start, env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if startup is None:  # learn how long start-up and compilation take here: until the first step lands
            while proc.poll() is None and not list((out / "steps").glob("[0-9]*")):
                time.sleep(0.01)
            startup = time.time() - began
        # from half the start-up time (killed while starting) to well into the generations and their saves
        deadline = began + rng.uniform(0.5 * startup, startup + 1.5)
        while time.time() < deadline and proc.poll() is None:
            time.sleep(0.01)
        if proc.poll() is not None:  # it finished before the kill
            assert proc.returncode == 0, proc.stderr.read()
            finished = True
            break
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
        landed.append(len(archive.open_run(out).generations) if (out / "run.json").exists() else -1)
    if not finished:
        done = subprocess.run(resume, env=env, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
    # the kills landed at many different points of the run, not all before it started
    assert len(set(landed)) >= 5, landed
    assert kills >= 15, kills
    assert archive.open_run(out).steps == archive.open_run(tmp_path / "reference").steps
    assert contents(out) == contents(tmp_path / "reference")
