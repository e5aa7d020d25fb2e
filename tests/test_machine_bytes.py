"""The same bytes on any machine, from inputs in any order.

Three things made a committed result depend on more than its inputs' values, each checked here:
- the package versions (constraints.txt, which the README's install commands and .ci/run pass to pip);
- the CPU: XLA compiles for the instruction set it finds, and OpenBLAS picks its kernel for the CPU, so
  np.linalg.lstsq gave other last digits on another machine (tt_jax.study.sums replaces it);
- the order: of the runs on the command line, of the rows in a per-seed file, of the generations asked for.
"""

from __future__ import annotations

import json
import os
import platform
import random
import re
import shutil
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

from tt_jax.study import sums

ROOT = Path(__file__).resolve().parent.parent
X86 = platform.machine().lower() in ("x86_64", "amd64")


def cpu_flags() -> set[str]:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return set()
    line = next((l for l in text.splitlines() if l.startswith("flags")), "")
    return set(line.split(":", 1)[-1].split())


def constraints() -> dict[str, str]:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, version = line.split("==")
            pins[name] = version
    return pins


# a fresh virtual environment in the clone, made and activated as a user does: a venv's suite must pass too
VENV = "python3 -m venv .venv && . .venv/bin/activate && "


def test_the_install_commands_use_the_constraints_and_the_installed_packages_are_them():
    readme = (ROOT / "README.md").read_text()
    commands = re.findall(r"^.*\bpip install .*$", readme, flags=re.M)[:2]
    assert len(commands) == 2 and all("-c constraints.txt" in c for c in commands), commands
    assert all(c.startswith(VENV) for c in commands), f"each install command starts with {VENV!r}: {commands}"
    ci = (ROOT / ".ci" / "run").read_text().strip().splitlines()[-1]
    assert ci == commands[1], ".ci/run must run exactly the README's test command"
    wrong = {name: (version, metadata.version(name)) for name, version in constraints().items()
             if metadata.version(name) != version}
    assert not wrong, (f"installed versions differ from constraints.txt (pinned, installed): {wrong}; install "
                       "with pip install -e '.[test]' -c constraints.txt")


def _python(code: str, **env) -> str:
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         env={**os.environ, **env}, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


@pytest.mark.slow  # over 5 s on the 2-core machine (starts several fresh interpreters)
@pytest.mark.skipif(not X86, reason="the instruction set is pinned on x86-64 only")
def test_reproducible_holds_xla_to_one_instruction_set_leaves_the_environment_and_the_users_choice_wins():
    show = ("import os, tt_jax; print(tt_jax.reproducible()['cpu_isa']); print(os.environ.get('XLA_FLAGS', '')); "
            "print(tt_jax.cpu_isa())")
    clean = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "TT_JAX_CPU_ISA")}

    def run(**env):
        out = subprocess.run([sys.executable, "-c", show], capture_output=True, text=True, timeout=120,
                             env={**clean, **env}, cwd=ROOT)
        assert out.returncode == 0, out.stderr
        return out.stdout.splitlines()

    assert run() == ["AVX2", "", "AVX2"]  # pinned for XLA, and XLA_FLAGS put back as it was: unset
    assert run(TT_JAX_CPU_ISA="native") == ["native", "", "native"]
    assert run(XLA_FLAGS="--xla_cpu_max_isa=AVX") == ["AVX", "--xla_cpu_max_isa=AVX", "AVX"]
    assert run(XLA_FLAGS="--xla_force_host_platform_device_count=2") == [
        "AVX2", "--xla_force_host_platform_device_count=2", "AVX2"]


@pytest.mark.slow  # a fresh interpreter
def test_importing_tt_jax_and_analysing_a_run_change_nothing_in_the_process():
    code = """
import os, sys, jax
env, stderr, devices = dict(os.environ), sys.stderr, jax.config.jax_num_cpu_devices
import tt_jax
from tt_jax.run.archive import open_run
from tt_jax.turn_taking.analysis import trails
from tt_jax.run.select import best_pairs
run = open_run("docs/runs/seed0")
a, b = best_pairs(run, [9990])
trails.trails(a, b, run.config, 50, 0.0, 0)
assert dict(os.environ) == env, "os.environ changed"
assert sys.stderr is stderr, "sys.stderr changed"
assert jax.config.jax_num_cpu_devices == devices, "jax_num_cpu_devices changed"
print(os.environ.get("XLA_FLAGS"), len(jax.devices()))
"""
    clean = {k: v for k, v in os.environ.items() if k not in ("XLA_FLAGS", "TT_JAX_CPU_ISA", "TT_JAX_CPU_DEVICES")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=clean, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["None", "1"], out.stdout  # JAX's own single CPU device, as without tt_jax


@pytest.mark.slow
@pytest.mark.skipif(not (X86 and {"avx2", "fma"} <= cpu_flags()), reason="needs an x86-64 CPU with AVX2 and FMA")
def test_the_instruction_set_changes_a_run_and_run_json_records_it(tmp_path):
    """Why the pin is needed: the same seed and config, compiled for AVX instead of AVX2, give another archive
    from its first generation. Held to AVX2 (the default), the run is the one an explicit AVX2 gives."""
    metrics = {}
    for isa in ("default", "AVX2", "AVX"):
        out = tmp_path / isa
        env = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"}
        env.pop("TT_JAX_CPU_ISA", None)
        if isa != "default":
            env["TT_JAX_CPU_ISA"] = isa
        done = subprocess.run([sys.executable, "scripts/evolve.py", "--seed", "3", "--generations", "1", "--out",
                               str(out), "--no-progress"], capture_output=True, text=True, timeout=300, env=env,
                              cwd=ROOT)
        assert done.returncode == 0, done.stderr
        metrics[isa] = (out / "metrics.jsonl").read_bytes()
        recorded = json.loads((out / "run.json").read_text())["computed_on"][0]["cpu_isa"]
        assert recorded == ("AVX2" if isa == "default" else isa)
    assert metrics["default"] == metrics["AVX2"]
    assert metrics["AVX"] != metrics["AVX2"]


def test_least_squares_is_lstsq_to_rounding_and_the_same_bits_in_any_order():
    rng = np.random.default_rng(0)
    for n in (4, 17, 100):
        X = np.column_stack([np.ones(n), rng.integers(0, 10_000, n) / 1000, np.arange(n) % 2])
        y = rng.normal(size=n)
        ours = sums.least_squares(X, y)
        np.testing.assert_allclose(ours, np.linalg.lstsq(X, y, rcond=None)[0], rtol=1e-12, atol=1e-13)
        for _ in range(5):
            p = rng.permutation(n)
            assert sums.least_squares(X[p], y[p]) == ours
    X = rng.normal(size=(12, 2))  # no constant column: nothing is centred
    y = rng.normal(size=12)
    np.testing.assert_allclose(sums.least_squares(X, y), np.linalg.lstsq(X, y, rcond=None)[0], rtol=1e-12)
    with pytest.raises(ValueError, match="rank-deficient"):
        sums.least_squares(np.column_stack([np.ones(5), np.ones(5) * 2]), np.arange(5.0))
    assert sums.mean([0.1] * 10) == 0.1 and np.isnan(sums.mean([]))  # fsum: 1.0 exactly


@pytest.mark.skipif(not X86, reason="OpenBLAS's x86 kernels")
def test_the_claims_fit_does_not_depend_on_the_blas_kernel():
    """The OpenBLAS kernel (chosen for the CPU; forced here with OPENBLAS_CORETYPE) changes np.linalg.lstsq's
    last bits on these rows, and not the claims' fit."""
    code = ("import numpy as np; from tt_jax.study import sums; rng = np.random.default_rng(1); out = []\n"
            "for n in (20, 57, 100, 131):\n"
            "    X = np.column_stack([np.ones(n), rng.integers(0, 10000, n) / 1000, rng.integers(0, 2, n)])\n"
            "    y = rng.normal(size=n)\n"
            "    out.append((float(np.linalg.lstsq(X, y, rcond=None)[0][2]), sums.least_squares(X, y)[2]))\n"
            "print(repr(out))")
    haswell, sandybridge = (eval(_python(code, OPENBLAS_CORETYPE=c)) for c in ("Haswell", "Sandybridge"))
    assert [o for _, o in haswell] == [o for _, o in sandybridge]
    if {"avx2", "fma"} <= cpu_flags():  # only there can the Haswell kernel run to differ
        assert [l for l, _ in haswell] != [l for l, _ in sandybridge]


def _shuffled_copy(source: Path, target: Path, rng: random.Random) -> None:
    """A per-seed evidence file with its pair rows and its supplement's rows in another order."""
    numbers = json.loads(source.read_text())
    rng.shuffle(numbers["pairs"])
    rng.shuffle(numbers["supplement"]["pairs"])
    target.write_text(json.dumps(numbers))


@pytest.mark.slow
def test_the_claims_from_shuffled_rows_and_runs_listed_in_reverse_are_the_committed_bytes(tmp_path, monkeypatch):
    """scripts/evidence.py on the committed per-seed files, each with its rows shuffled, and the runs listed in
    reverse: evidence.json and claims.md are the committed files byte for byte."""
    from tt_jax.cli import evidence

    committed = ROOT / "docs" / "results" / "evidence"
    out = tmp_path / "evidence"
    out.mkdir()
    rng = random.Random(7)
    for seed in range(8):
        _shuffled_copy(committed / f"seed{seed}.json", out / f"seed{seed}.json", rng)
    monkeypatch.chdir(ROOT)  # the per-seed files name their runs as the workflow gave them
    runs = [f"docs/runs/seed{s}" for s in reversed(range(8))]
    assert evidence.main([*runs, "--out", str(out), "--no-progress"]) == 0
    for name in ("evidence.json", "claims.md"):
        assert (out / name).read_bytes() == (committed / name).read_bytes(), name


@pytest.mark.slow
def test_a_seeds_measurement_does_not_depend_on_the_order_of_its_generations():
    """evidence.measure_seed numbers each pair's noise by its place in the batch: asked for the generations in
    another order, it measures them in increasing order and gives the same rows."""
    from tt_jax.run.archive import open_run
    from tt_jax.turn_taking.study import evidence

    run = open_run(ROOT / "docs" / "runs" / "seed0")
    measure = lambda gens: evidence.measure_seed(run, gens, steps=300, transient=100, window=(150, 300),
                                                 noise_levels=(0.0, 0.02, 0.1), noise_repeats=2, permutations=20)
    forward = measure([100, 4000, 9900])
    backward = measure([9900, 100, 4000])
    assert [r["generation"] for r in forward] == [100, 4000, 9900]
    assert json.dumps(backward) == json.dumps(forward)


@pytest.mark.slow
def test_the_tables_from_reordered_per_seed_files_and_runs_listed_in_reverse_are_the_committed_bytes(tmp_path,
                                                                                                   monkeypatch):
    """scripts/confirm.py deciding the exploratory set from the committed per-seed files, each with its
    generation-keyed mappings in another order and its base rows shuffled, the runs listed in reverse: the
    results, both tables and the forest plot are the committed files byte for byte."""
    from tt_jax.cli import confirm

    committed = ROOT / "docs" / "results" / "confirmatory" / "exploratory"
    out = tmp_path / "exploratory"
    shutil.copytree(committed / "attractors", out / "attractors")
    rng = random.Random(3)
    for seed in range(8):
        kept = json.loads((committed / f"seed{seed}.json").read_text())
        numbers = kept["numbers"]
        for key in ("dense", "unselected"):
            items = list(numbers[key].items())
            rng.shuffle(items)
            numbers[key] = dict(items)
        rng.shuffle(numbers["base"])
        (out / f"seed{seed}.json").write_text(json.dumps(kept))
    monkeypatch.chdir(ROOT)
    runs = [f"docs/runs/seed{s}" for s in reversed(range(8))]
    assert (
        confirm.main(
            [
                *runs,
                "--set",
                "exploratory",
                "--out",
                str(out),
                "--plan",
                "tt_jax/data/confirmatory_plan.json",
                "--addendum",
                "docs/results/confirmatory/addendum.json",
                "--no-progress",
            ]
        )
        == 0
    )
    for name in ("results.json", "table.md", "per_seed.md", "forest.png"):
        assert (out / name).read_bytes() == (committed / name).read_bytes(), name
