"""The same generation on one and on two CPU devices gives the same fitness."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # subprocesses: `pytest -m "not slow"` skips them while developing

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = """
import json, sys
sys.path.insert(0, "tests")
import tt_jax, jax, numpy as np
tt_jax.reproducible()
from conftest import tiny_config
from tt_jax.run.evaluator import Evaluator
from tt_jax.turn_taking.model import network
config = tiny_config().replace(ga={"population": 5, "elites": 2})  # 25 pairings: padded on 2 devices
pops = network.random_genomes(jax.random.PRNGKey(0), 10, config.network)
ev = Evaluator(config)(pops[:5], pops[5:], jax.random.PRNGKey(1))
print(json.dumps({"devices": len(jax.devices()), "a": np.asarray(ev.fitness_a).tolist(),
                  "b": np.asarray(ev.fitness_b).tolist(), "turns": np.asarray(ev.games.turn_a).tolist()}))
"""


def run_on(devices: int) -> dict:
    # on the CPU even where a GPU is present: this is about splitting games over XLA's host devices
    env = dict(os.environ, XLA_FLAGS=f"--xla_force_host_platform_device_count={devices}", JAX_PLATFORMS="cpu")
    out = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, env=env, capture_output=True, text=True,
                         timeout=300, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_one_and_two_devices_give_the_same_fitness():
    one, two = run_on(1), run_on(2)
    assert one.pop("devices") == 1 and two.pop("devices") == 2
    assert one == two


@pytest.mark.parametrize("order", ["tt_jax first", "jax first", "jax used first", "no call"])
def test_one_device_per_core_whatever_the_import_order(order):
    """tt_jax.reproducible() gives one CPU device a core whether jax or tt_jax is imported first (the usual order
    in a notebook is jax first); only a JAX computation before it fixes the count, and then one line says how to
    get the committed setting. Without the call, importing tt_jax leaves JAX's own single device."""
    first = {
        "tt_jax first": "import tt_jax, jax; tt_jax.reproducible()",
        "jax first": "import jax, tt_jax; tt_jax.reproducible()",
        "jax used first": "import jax; jax.numpy.zeros(1).block_until_ready(); import tt_jax; tt_jax.reproducible()",
        "no call": "import tt_jax, jax",
    }[order]
    env = {k: v for k, v in os.environ.items() if k != "XLA_FLAGS"} | {
        "TT_JAX_CPU_DEVICES": "2",
        "JAX_PLATFORMS": "cpu",
    }
    out = subprocess.run([sys.executable, "-c", f"{first}; print(len(jax.devices()))"], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=120, check=True)
    said = [line for line in out.stderr.splitlines() if line.startswith("tt_jax:")]
    if order == "jax used first":
        assert out.stdout.split() == ["1"] and len(said) == 1 and "call tt_jax.reproducible() before" in said[0]
    else:
        assert out.stdout.split() == ["1" if order == "no call" else "2"] and not said
