"""The same generation on one and on two CPU devices gives the same fitness."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SCRIPT = """
import json, sys
sys.path.insert(0, "tests")
import tt_jax, jax, numpy as np
from conftest import tiny_config
from tt_jax import network
from tt_jax.evaluate import Evaluator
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
