"""The code keeps its own rules: ruff, configured in pyproject.toml (the line length, pyflakes, pycodestyle's
errors), finds nothing in the package, the tests, the benchmarks or the scripts."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_finds_nothing():
    ruff = shutil.which("ruff") or shutil.which("ruff", path=str(Path(sys.executable).parent))
    if ruff is None:
        pytest.skip("ruff is in the test extras: pip install -e '.[test]' -c constraints.txt")
    done = subprocess.run([ruff, "check", "tt_jax", "tests", "benchmarks", "scripts"], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
