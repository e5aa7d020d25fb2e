"""The package as a stranger installs it: a wheel built from this checkout, installed (not editable) into a fresh
virtual environment, used from a folder outside the checkout through the `tt-jax` console script. It evolves,
writes, registers, evolves, exports and decides a tiny study, and its --help quotes measured durations: nothing
the package reads at run time lies outside it (tt_jax/data)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the venv's tt-jax, an environment for it): the wheel installed without its dependencies into a venv that
    sees this interpreter's (so no download), checked to import from the venv, not from the checkout."""
    folder = tmp_path_factory.mktemp("wheel")
    source = folder / "source"  # a copy of the checkout's files: building writes build/ where it builds
    files = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.splitlines()
    for name in files:
        if (ROOT / name).exists() or (ROOT / name).is_symlink():
            (source / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, source / name, follow_symlinks=False)  # tt_jax/data's links stay links
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", str(source), "-w",
                            str(folder / "dist"), "-q"], capture_output=True, text=True, timeout=600)
    assert built.returncode == 0, built.stdout + built.stderr
    wheel = next((folder / "dist").glob("tt_jax-*.whl"))
    venv = folder / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True, timeout=300)
    python = venv / "bin" / "python"
    done = subprocess.run([str(python), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    where = subprocess.run([str(python), "-c", "import tt_jax; print(tt_jax.__file__)"], capture_output=True,
                           text=True, env=env, cwd=folder, timeout=120).stdout.strip()
    assert where.startswith(str(venv)), f"tt_jax imported from {where}, not the installed wheel"
    return venv / "bin" / "tt-jax", env, folder


def tt(installed, *args, cwd: Path, timeout: int = 600) -> str:
    command, env, _ = installed
    done = subprocess.run([str(command), *args], capture_output=True, text=True, env=env, cwd=cwd, timeout=timeout)
    assert done.returncode == 0, (args, done.stdout + done.stderr)
    return done.stdout


@pytest.mark.slow
def test_the_wheel_evolves_and_its_help_quotes_measured_durations(installed, tmp_path):
    tt(installed, "evolve", "--seed", "0", "--generations", "3", "--out", "run", "--no-progress", cwd=tmp_path)
    assert len((tmp_path / "run" / "metrics.jsonl").read_text().splitlines()) == 3
    for command in ("evolve", "register", "study", "trails"):
        text = tt(installed, command, "--help", cwd=tmp_path)
        assert "takes:" in text and "not measured" not in text, text


@pytest.mark.slow
def test_the_wheel_writes_registers_and_decides_a_tiny_study(installed, tmp_path):
    tt(installed, "new_study", "studies/tiny", "--generations", "3", "--arm", "low", "0-1",
       '{"game": {"sensor_noise": 0.05}}', "--arm", "high", "2-3", '{"game": {"sensor_noise": 0.2}}',
       "--compare", "final_best_fitness", "high", "above", "low", "0.05", "--paper", "turn_taking_evolves", "low",
       cwd=tmp_path)
    out = tt(installed, "register", "studies/tiny", "--underpowered", cwd=tmp_path)
    assert "| final_best_fitness_high_vs_low |" in out and "registered studies/tiny/plan.json" in out, out
    for arm, seeds, noise in (("low", "0,1", 0.05), ("high", "2,3", 0.2)):
        (tmp_path / f"{arm}.json").write_text(json.dumps({"game": {"sensor_noise": noise}}))
        tt(installed, "evolve", "--seeds", seeds, "--generations", "3", "--config", f"{arm}.json", "--out",
           f"checkpoints/studies/tiny/{arm}", "--plan", "studies/tiny/plan.json", "--no-progress", cwd=tmp_path)
        for seed in seeds.split(","):
            tt(installed, "export", f"checkpoints/studies/tiny/{arm}/seed{seed}", "--out",
               f"studies/tiny/exports/{arm}/seed{seed}", "--best-every", "1", "--elites-every", "2", cwd=tmp_path)
    tt(installed, "study", "studies/tiny", "--no-progress", cwd=tmp_path)
    result = json.loads((tmp_path / "studies" / "tiny" / "results" / "results.json").read_text())
    assert [r["verdict"] for r in result["claims"]] == ["inconclusive (too few seeds)"] * 2
    assert (tmp_path / "studies" / "tiny" / "results" / "index.html").is_file()
