"""The GPU benchmark (benchmarks/accelerator.sh and accelerator.py) is ready where none is lent: on a CPU-only
machine each says so in one line and measures nothing, and --quick runs the whole path (every figure, the
measurement's stages, the bit-for-bit comparison, the JSON) in miniature on the CPU."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tt_jax.turn_taking.study.confirmatory_measure import STAGES

ROOT = Path(__file__).resolve().parents[1]
no_gpu = pytest.mark.skipif(shutil.which("nvidia-smi") is not None, reason="a GPU machine: the script measures it")


def run(*argv, timeout=600):
    r = subprocess.run(list(argv), cwd=ROOT, capture_output=True, text=True, timeout=timeout,
                       env={**os.environ, "JAX_PLATFORMS": ""})
    return r.returncode, r.stdout, r.stderr


@no_gpu
@pytest.mark.slow
def test_without_a_gpu_each_says_so_in_one_line():
    before = sorted((ROOT / "tt_jax" / "data" / "benchmarks").iterdir())
    for argv in (["bash", "benchmarks/accelerator.sh"], [sys.executable, "benchmarks/accelerator.py"]):
        code, out, err = run(*argv)
        assert code == 0 and err == "" and len(out.strip().splitlines()) == 1, (argv, out, err)
        assert "no GPU found" in out and "nothing measured" in out
    assert sorted((ROOT / "tt_jax" / "data" / "benchmarks").iterdir()) == before


@pytest.mark.slow
def test_the_quick_path_measures_everything_on_the_cpu(tmp_path):
    code, out, err = run(sys.executable, "benchmarks/accelerator.py", "--quick", "--out", str(tmp_path / "a.json"),
                         timeout=1200)
    assert code == 0, err
    result = json.loads((tmp_path / "a.json").read_text())
    figures = result["figures"]["cpu"]
    assert set(figures) == {"generation_exact_1", "generation_exact_2", "generation_rk4_1", "measure_seed"}
    assert all(figures[k]["seconds_per_seed_generation"] > 0 for k in figures if k.startswith("generation"))
    assert list(figures["measure_seed"]["stages"]) == list(STAGES)
    same = result["bit_for_bit"]["cpu_vs_cpu"]
    assert same["whole_file_equal"] and same["switches_equal"] == same["dense_pairs"] == 12
    assert result["machine"]["platform"] == "cpu" and "cpu measure_seed" in out
