"""Every bad input of the command line: one line on stderr, exit code 2, nothing on disk changed."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tt_jax.cli.evolve import main
from tt_jax.run import archive
from tt_jax.run.evolve import evolve

from conftest import assert_refused, snapshot, tiny_config

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def existing_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("cli") / "run"
    evolve(path, config=tiny_config(), seed=0)
    return path


def write_config(tmp_path, data):
    path = tmp_path / f"config{len(list(tmp_path.glob('config*.json')))}.json"
    if isinstance(data, bytes):
        path.write_bytes(data)
    else:
        path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def tiny_dict(**ga):
    data = tiny_config().to_dict()
    data["ga"].update(ga)
    return data


def other_version(tmp_path, existing_run, name="old", **changes):
    """A copy of the run whose run.json has `changes` (a None value removes the field)."""
    import shutil

    path = tmp_path / name
    shutil.copytree(existing_run, path)
    manifest = {**json.loads((path / "run.json").read_text()), "version": 0, **changes}
    (path / "run.json").write_text(json.dumps({k: v for k, v in manifest.items() if v is not None}))
    return path


def test_a_run_of_the_threefry_engine_opens_but_is_not_resumed(tmp_path, existing_run, capsys):
    """Runs made before the counter-based noise (no `engine` in run.json) are analysed, never continued."""
    from tt_jax.run.archive import open_run

    old = other_version(tmp_path, existing_run, "engine1", version=1, engine=None)
    run = open_run(old)
    a, b = run.elites(run.generations[-1])
    assert a.shape[0] == run.config.ga.elites
    assert_refused(main, ["--resume", "--out", str(old)], "engine 1", capsys, old)


def bad_inputs(tmp_path, existing_run):
    """(argv, watched folder, expected words) for every bad input."""
    cases = {
        "elites above population": (["--config", write_config(tmp_path, tiny_dict(elites=5))], "elites"),
        "population below two": (["--config", write_config(tmp_path, tiny_dict(population=1, elites=1))], "population"),
        "negative noise": (["--config", write_config(tmp_path, {"game": {"sensor_noise": -0.1}})], "sensor_noise"),
        "zero steps": (["--config", write_config(tmp_path, {"game": {"episode_lengths": [0, 10]}})], "episode_lengths"),
        "zero substeps": (["--config", write_config(tmp_path, {"vehicle": {"substeps": 0}})], "substeps"),
        "unknown key": (["--config", write_config(tmp_path, {"ga": {"popsize": 5}})], "unknown key"),
        "unknown section": (["--config", write_config(tmp_path, {"arena": {}})], "unknown key"),
        "wrong type": (["--config", write_config(tmp_path, {"ga": {"population": "15"}})], "integer"),
        "not json": (["--config", write_config(tmp_path, "{ga: 1")], "not valid JSON"),
        "not utf-8": (["--config", write_config(tmp_path, "{}".encode("utf-16"))], "not UTF-8"),  # starts ff fe
        "missing config": (["--config", tmp_path / "nope.json"], "cannot read"),
        "phi too wide": (["--config", write_config(tmp_path, {"game": {"rear_scope_phi": 2.0}})], "rear_scope_phi"),
        "run exists": ([], "already holds a run"),
        "resume nothing": (["--resume", "--out", tmp_path / "empty"], "no run to resume"),
        "resume other config": (["--resume", "--config", write_config(tmp_path, tiny_dict(population=5))],
                                "differs"),
        "resume other seed": (["--resume", "--seed", "9"], "differs"),
        "resume other integrator": (["--resume", "--integrator", "rk4"], "differs"),
        "unknown integrator": (["--integrator", "euler"], "invalid choice"),
        "not a folder": (["--out", write_config(tmp_path, {})], "not an empty folder"),
        "zero generations": (["--generations", "0"], "generations"),
        "negative seed": (["--seed", "-1"], "seed"),
        "unknown option": (["--populaton", "3"], "unrecognized"),
        "bad seed list": (["--seeds", "3-1"], "3-1 ends before it starts"),
        "config not an object": (["--config", write_config(tmp_path, [1, 2])], "JSON object"),
        "section not an object": (["--config", write_config(tmp_path, {"game": 5})], "JSON object"),
        "not a number": (["--config", write_config(tmp_path, '{"game": {"sensor_noise": NaN}}')], "finite"),
        "tuple of wrong length": (["--config", write_config(tmp_path, {"game": {"start_a": [1.0]}})], "2 entries"),
        "run of another version": (["--resume", "--out", other_version(tmp_path, existing_run)], "version"),
        "seed and seeds": (["--seed", "1", "--seeds", "0-1"], "not allowed"),
        "resume seeds without runs": (["--resume", "--seeds", "0-1", "--out", tmp_path / "empty"], "no run to resume"),
        "coordinator alone": (["--coordinator", "127.0.0.1:12355"], "go together"),
        "process id too high": (["--coordinator", "127.0.0.1:12355", "--num-processes", "2", "--process-id", "2"],
                                "must be below"),
        "coordinator without port": (["--coordinator", "localhost", "--num-processes", "1", "--process-id", "0"],
                                     "HOST:PORT"),
    }
    for name, (argv, words) in cases.items():
        argv = [str(a) for a in argv]
        if "--out" not in argv:
            argv += ["--out", str(existing_run)]
        yield name, argv, words


def test_every_bad_input_gives_one_line_and_exit_2(tmp_path, existing_run, capsys):
    (tmp_path / "empty").mkdir()
    cases = list(bad_inputs(tmp_path, existing_run))
    assert len(cases) >= 25
    for name, argv, words in cases:
        assert_refused(main, argv, words, capsys, tmp_path, existing_run)


def test_a_folder_being_written_is_refused(existing_run, capsys):
    lock = archive.RunLock(existing_run).acquire()
    try:
        before = snapshot(existing_run)
        assert main(["--resume", "--out", str(existing_run), "--generations", "8", "--no-progress"]) == 2
        assert "another process" in capsys.readouterr().err
        assert snapshot(existing_run) == before
    finally:
        lock.release()


def run_script(*args, **kwargs):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, str(ROOT / "scripts" / "evolve.py"), *map(str, args)], cwd=ROOT,
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kwargs)


@pytest.mark.slow
def test_script_runs_with_progress_bar_and_ctrl_c_saves(tmp_path):
    config = write_config(tmp_path, tiny_dict(generations=100_000, checkpoint_every=1000))
    out = tmp_path / "run"
    proc = run_script("--config", config, "--out", out, "--seed", 1)
    deadline = time.time() + 120
    while time.time() < deadline and not (out / "run.json").exists():
        time.sleep(0.2)
    time.sleep(4)  # let it evolve some generations past compilation
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    assert "gen/s" in stderr and "fA=" in stderr  # the progress bar
    assert f"results in {out}" in stdout and "--resume" in stdout
    run = archive.open_run(out)
    assert 0 < len(run.generations) < 100_000  # the interrupted chunk was saved, not lost
    done = len(run.generations)
    proc = run_script("--resume", "--out", out, "--generations", done + 3, "--no-progress")
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 0, stderr
    assert len(archive.open_run(out).generations) == done + 3
    assert (out / "metrics.jsonl").read_text().count("\n") == done + 3
