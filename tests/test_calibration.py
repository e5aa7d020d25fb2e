"""Calibration sweeps: every variant on every seed, scored, written, and resumed rather than recomputed."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from tt_jax.turn_taking.analysis import calibration

from conftest import snapshot, tiny_config

pytestmark = pytest.mark.slow  # subprocesses: `pytest -m "not slow"` skips them while developing

ROOT = Path(__file__).resolve().parents[1]


def sweep_file(tmp_path, variants):
    base = tiny_config().to_dict()
    path = tmp_path / "sweep.json"
    path.write_text(json.dumps({"base": base, "variants": variants}))
    return path


def run(*args):
    return subprocess.run([sys.executable, str(ROOT / "scripts" / "calibrate.py"), *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)


def test_sweep_scores_every_variant_and_resumes(tmp_path):
    path = sweep_file(tmp_path, {"plain": {}, "no_noise": {"game": {"sensor_noise": 0.0}}})
    _, variants = calibration.load_sweep(path)
    assert variants["no_noise"].game.sensor_noise == 0.0 and variants["plain"] == tiny_config()
    out = tmp_path / "out"
    done = run(path, "--seeds", "0,1", "--out", out)
    assert done.returncode == 0, done.stderr
    results = json.loads((out / "calibration.json").read_text())
    assert set(results) == {"plain", "no_noise"}
    assert [r["seed"] for r in results["plain"]] == [0, 1]
    assert all(r["generations"] == 6 and 0 <= r["noise_free_turn_performance"] <= 1 for r in results["no_noise"])
    assert "| no_noise | 1 |" in done.stdout
    before = snapshot(out / "plain")
    again = run(path, "--seeds", "0,1", "--out", out, "--only", "plain")
    assert again.returncode == 0, again.stderr
    assert snapshot(out / "plain") == before  # finished runs are read, not evolved again
    assert json.loads((out / "calibration.json").read_text()) == results


def test_bad_sweep_files(tmp_path):
    for text, words in (("{", "not valid JSON"), ('{"variants": 3}', "must be an object"),
                        ('{"variants": {"a/b": {}}}', "names a folder"),
                        ('{"variants": {"x": {"ga": {"popsize": 3}}}}', "unknown key")):
        path = tmp_path / "bad.json"
        path.write_text(text)
        done = run(path, "--out", tmp_path / "out")
        assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, (text, done.stderr)
        assert words in done.stderr, (text, done.stderr)
        assert not (tmp_path / "out").exists()
    done = run(sweep_file(tmp_path, {"a": {}}), "--out", tmp_path / "out", "--only", "b")
    assert done.returncode == 2 and "no variant 'b'" in done.stderr
