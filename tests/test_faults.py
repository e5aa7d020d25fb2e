"""Kill the evolution with SIGKILL at random moments, resume, repeat: the archive ends up as if never killed."""

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tt_jax.run import archive
from tt_jax.run.evolve import evolve

from conftest import tiny_config
from test_archive import contents

pytestmark = pytest.mark.slow  # subprocesses: `pytest -m "not slow"` skips them while developing

ROOT = Path(__file__).resolve().parents[1]
KILLS = int(
    os.environ.get("TT_JAX_KILLS", "20")
)  # the suite's 20; a longer campaign: TT_JAX_KILLS=200 pytest -s -k sigkills


def step_names(out):
    steps = out / "steps"
    return [p.name for p in steps.iterdir()] if steps.exists() else []


def newest_step(out):
    """The newest finished step (orbax writes `N.orbax-checkpoint-tmp...` and renames it `N` when the save ends)."""
    return max((int(name) for name in step_names(out) if name.isdigit()), default=0)


def saves_in_progress(out):
    return {name for name in step_names(out) if "tmp" in name}


def test_random_sigkills_lose_nothing(tmp_path):
    # games long enough that a generation takes some milliseconds, and a save every 5 generations, so kills
    # land in start-up, in generations and in saves
    config = tiny_config(generations=100, checkpoint_every=5).replace(game={"episode_lengths": [100, 150]})
    (tmp_path / "config.json").write_text(config.to_json())
    out, total = tmp_path / "run", config.ga.generations
    script = [sys.executable, str(ROOT / "scripts" / "evolve.py"), "--out", str(out), "--no-progress"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    rng = random.Random(0)
    kills, landed, startup, in_save = 0, [], 0.0, 0
    while kills < KILLS:
        began, before, cut_short = time.time(), newest_step(out), saves_in_progress(out)
        args = ["--resume", "--generations", str(total)] if (out / "run.json").exists() else \
            ["--config", str(tmp_path / "config.json"), "--seed", "2"]
        proc = subprocess.Popen(script + args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        # A quarter of the kills land in start-up (loading, restoring, compiling), timed from the longest
        # start-up seen so far; the rest wait until this process has finished a step of its own, then land a
        # random moment later (in a generation or a save) or, one in four, as soon as the next save begins.
        # Waiting for progress, rather than guessing a delay, keeps the kills spread over the run on machines
        # whose resume is slower than their fresh start.
        mode = rng.choice(["start-up", "save", "later", "later"]) if startup else "later"
        if mode == "start-up":
            deadline = began + rng.uniform(0.0, startup)
        else:
            while proc.poll() is None and newest_step(out) == before:
                assert time.time() - began < 300, "no new step within 300 s of a (re)start"
                time.sleep(0.005)
            startup = max(startup, time.time() - began)
            deadline = time.time() + rng.uniform(0.0, 0.3)
        due = (lambda: saves_in_progress(out) - cut_short) if mode == "save" else (lambda: time.time() >= deadline)
        while proc.poll() is None and not due():
            time.sleep(0.002)
        if proc.poll() is not None:  # the run reached its end before the kill: extend it and go on
            assert proc.returncode == 0, proc.stderr.read()
            total += 50
            continue
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        kills += 1
        in_save += bool(saves_in_progress(out) - cut_short)  # this kill cut a save short: its folder is left
        landed.append(len(archive.open_run(out).generations) if (out / "run.json").exists() else -1)
    done = subprocess.run(script + ["--resume", "--generations", str(total)], env=env, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    print(f"{kills} kills, {in_save} during a save, landed with these generations archived: {landed}")
    assert len(set(landed)) >= 5, landed  # the kills landed at many points of the run
    assert in_save >= 1
    evolve(tmp_path / "reference", config=config.replace(ga={"generations": total}), seed=2)
    assert archive.open_run(out).steps == archive.open_run(tmp_path / "reference").steps
    assert contents(out) == contents(tmp_path / "reference")


@pytest.mark.parametrize("process", ["writer", "non-writer"])
def test_non_finite_fitness_stops_the_run_without_archiving_it(process, tmp_path, monkeypatch, capsys):
    """The same one line on the writing process and on a process that writes nothing (jax.distributed, process
    id > 0), which once raised an IndexError instead (its list of writers is empty)."""
    import numpy as np

    from tt_jax.cli.evolve import main
    from tt_jax.run import distributed
    from tt_jax.run import evaluator as evaluate

    if process == "non-writer":
        monkeypatch.setattr(distributed, "is_writer", lambda: False)

    real = evaluate.Evaluator.__call__
    calls = []

    def poisoned(self, pops_a, pops_b, keys):
        ev = real(self, pops_a, pops_b, keys)
        calls.append(1)
        if len(calls) == 7:  # generation 6
            return ev._replace(fitness_a=np.full_like(ev.fitness_a, np.nan))
        return ev

    monkeypatch.setattr(evaluate.Evaluator, "__call__", poisoned)
    config = tmp_path / "config.json"
    config.write_text(tiny_config(generations=10, checkpoint_every=4).to_json())
    out = tmp_path / "run"
    assert main(["--config", str(config), "--out", str(out), "--no-progress"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "non-finite fitness at generation 6" in err[0] and "generation 4" in err[0]
    if process == "non-writer":
        assert not (out / "run.json").exists()  # a process that does not write never touches the folder
        return
    run = archive.open_run(out)
    assert run.generations.tolist() == [0, 1, 2, 3]  # nothing of generation 6, nor of 4-5 whose step never came
    assert all(np.isfinite(run.fitness(g)[0]).all() for g in run.generations)
