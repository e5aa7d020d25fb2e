"""The package as a stranger installs it: an sdist built from this checkout, a wheel built from that sdist (as
pip builds one from an index), installed (not editable) into a fresh virtual environment, used from a folder
outside the checkout through the `tt-jax` console script. It evolves; it writes, registers and runs a tiny study
to its decision (`tt-jax study run`, the workflow shipped in the package), naming no file of the checkout; and its
--help quotes measured durations: nothing the package reads at run time lies
outside it (tt_jax/data), and the sdist and the wheel hold those files' real bytes."""

from __future__ import annotations

import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
import tarfile
import zipfile
from pathlib import Path

import pytest

from conftest import ROOT


def run(*argv, **options) -> subprocess.CompletedProcess:
    """A command that must succeed: on failure, the assertion shows what it printed."""
    done = subprocess.run([str(a) for a in argv], capture_output=True, text=True, timeout=600, **options)
    assert done.returncode == 0, (argv, done.stdout + done.stderr)
    return done


def checkout_copy(folder: Path) -> Path:
    """A copy of the checkout's files (tracked and not ignored): building writes build/ where it builds."""
    files = run("git", "ls-files", "--cached", "--others", "--exclude-standard", cwd=ROOT).stdout.splitlines()
    for name in files:
        if (ROOT / name).exists() or (ROOT / name).is_symlink():
            (folder / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, folder / name, follow_symlinks=False)  # a link stays a link, to be caught
    return folder


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> tuple[Path, Path]:
    """(the sdist, the wheel built from it): the sdist by the project's own build backend (setuptools, called
    as pip calls it: no download), the wheel by pip from the unpacked sdist."""
    folder = tmp_path_factory.mktemp("build")
    source = checkout_copy(folder / "source")
    name = run(sys.executable, "-c", "import sys; from setuptools import build_meta; "
               "print(build_meta.build_sdist(sys.argv[1]))", folder / "sdist", cwd=source).stdout.split()[-1]
    sdist = folder / "sdist" / name
    with tarfile.open(sdist) as archive:
        safe = {"filter": "data"} if hasattr(tarfile, "data_filter") else {}  # where this Python has it
        archive.extractall(folder / "unpacked", **safe)
    unpacked = next((folder / "unpacked").iterdir())
    run(sys.executable, "-m", "pip", "wheel", "--no-deps", unpacked, "-w", folder / "dist", "-q")
    return sdist, next((folder / "dist").glob("tt_jax-*.whl"))


def site_folders() -> list[str]:
    """Where the running environment's packages are: its site-packages (a venv's own, where pytest runs in one)."""
    paths = sysconfig.get_paths()
    return list(dict.fromkeys([*site.getsitepackages(), paths["purelib"], paths["platlib"]]))


@pytest.fixture(scope="module")
def installed(built, tmp_path_factory):
    """(the venv's tt-jax, an environment for it, a folder): the wheel installed without its dependencies into
    a venv that sees the running environment's packages (so no download), checked to import from the venv, not
    from the checkout. A venv made with --system-site-packages sees its base interpreter's packages only, not
    those of a venv pytest runs in; so it is made from that base, and a .pth adds the running environment's
    site-packages after the venv's own, where the wheel's tt_jax is found first. A .pth's plain lines add the
    folders without running the .pth files in them, so an editable install of the checkout there stays out."""
    folder = tmp_path_factory.mktemp("wheel")
    venv = folder / "venv"
    run(getattr(sys, "_base_executable", None) or sys.executable, "-m", "venv", "--system-site-packages", venv)
    python = venv / "bin" / "python"
    own = run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])").stdout.strip()
    (Path(own) / "tt_jax_test_running_env.pth").write_text("".join(f"{p}\n" for p in site_folders()))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}  # the checkout is on no path
    run(python, "-m", "pip", "install", "--no-deps", "--no-index", "-q", built[1], env=env)
    where, jax = run(python, "-c", "import jax, tt_jax; print(tt_jax.__file__); print(jax.__file__)", env=env,
                     cwd=folder).stdout.split()
    assert where.startswith(str(venv)), f"tt_jax imported from {where}, not the installed wheel"
    assert jax.startswith(tuple(site_folders())), f"jax imported from {jax}, not from {site_folders()}"
    return venv / "bin" / "tt-jax", env, folder


def shipped() -> dict[str, bytes]:
    """What tt_jax/data ships (pyproject's package-data: the JSON files and the catalog's hash), by path in the
    package, with the checkout's bytes."""
    names = run("git", "ls-files", "tt_jax/data", cwd=ROOT).stdout.splitlines()
    return {n: (ROOT / n).read_bytes() for n in names if n.endswith((".json", ".sha256"))}


@pytest.mark.slow
def test_the_sdist_and_the_wheel_built_from_it_hold_the_data_as_real_files(built):
    sdist, wheel = built
    want = shipped()
    assert "tt_jax/data/confirmatory_plan.sha256" in want and len(want) > 10, sorted(want)
    with tarfile.open(sdist) as archive:
        members = {m.name.split("/", 1)[1]: m for m in archive.getmembers() if "/tt_jax/data/" in m.name}
        assert not [n for n, m in members.items() if not (m.isfile() or m.isdir())], "links in the sdist"
        assert {n: archive.extractfile(members[n]).read() for n in want if n in members} == want
    with zipfile.ZipFile(wheel) as archive:
        data = [i for i in archive.infolist() if i.filename.startswith("tt_jax/data/")]
        links = [i.filename for i in data if (i.external_attr >> 16) & 0o170000 == 0o120000]
        assert not links, f"links in the wheel: {links}"
        held = {i.filename: archive.read(i) for i in data if not i.filename.endswith(".py")}
    assert held == want, sorted(set(held) ^ set(want))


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
    # fresh seeds (the package's catalog knows the confirmatory study's 0-31), a hypothesis, and no power source
    # for 2 seeds an arm, said so
    tt(installed, "new-study", "studies/tiny", "--generations", "3", "--arm", "low", "900-901",
       '{"game": {"sensor_noise": 0.05}}', "--arm", "high", "902-903", '{"game": {"sensor_noise": 0.2}}',
       "--compare", "final_best_fitness", "high", "above", "low", "0.05", "--paper", "turn_taking_evolves", "low",
       "--hypothesis", "final_best_fitness_high_vs_low", "louder noise selects fitter pairs", cwd=tmp_path)
    out = tt(installed, "register", "studies/tiny", "--underpowered", "--no-power", "a test of the wheel",
             cwd=tmp_path)
    assert "| final_best_fitness_high_vs_low |" in out and "registered studies/tiny/plan.json" in out, out
    # the whole study by the workflow shipped in the package; uncommitted (this folder is no git repository)
    ran = tt(installed, "study", "run", "studies/tiny", "-c", "2", "--", "--config", "run_uncommitted=true",
             cwd=tmp_path, timeout=900)
    said = [out, ran, *(f.read_text() for f in sorted((tmp_path / "logs").rglob("*.log")))]
    status = tt(installed, "study", "status", "studies/tiny", cwd=tmp_path)
    assert "decided: nothing left to run" in status, status
    said.append(status)
    for command in ("new-study", "register", "study", "evolve", "export"):
        said.append(tt(installed, command, "--help", cwd=tmp_path))
    assert not [t for t in said if "scripts/" in t or ".py " in t], "a message names a file of the checkout"
    result = json.loads((tmp_path / "studies" / "tiny" / "results" / "results.json").read_text())
    assert [r["verdict"] for r in result["claims"]] == ["inconclusive (too few seeds)"] * 2
    assert (tmp_path / "studies" / "tiny" / "results" / "index.html").is_file()
