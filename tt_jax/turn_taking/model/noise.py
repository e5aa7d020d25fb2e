"""Counter-based sensor noise: every number a pure function of (the game's key, step, agent, input neuron).

Each game's key is split from its generation's key by its game index (`evaluate.game_keys`), so a noise value
depends only on (generation key, game index, step, agent, input neuron): never on how many games, seeds,
devices or processes share a call, nor on the order they are computed in.

The generator is a keyed integer hash of the counter c = (step * 2 + agent) * 3 + input:

    x = lowbias32(c * 0x9E3779B9 + k0)        (a Weyl step of the golden ratio, then a mix)
    x = lowbias32(x ^ k1)                       (the second key word, mixed again)
    u = (2 (x >> 8) + 1 - 2^24) / 2^24          (the top 24 bits, centred: u in (-1, 1), exact in float32)

with (k0, k1) the two 32-bit words of the game's key and lowbias32 C. Wellons' two-round multiply-xorshift
mixer (github.com/skeeto/hash-prospector, 2018: x ^= x >> 16; x *= 0x7feb352d; x ^= x >> 15; x *= 0x846ca68b;
x ^= x >> 16), the best of its searched family at full avalanche. Two keyed rounds cost about 20 integer
operations per number, all of them vectorised by XLA:CPU, where threefry (`jax.random.uniform`) costs about
ten times as much; `tests/test_noise.py` checks the statistics (mean, variance, Kolmogorov-Smirnov on 10^6
draws, correlation of neighbouring counters, steps, agents and games).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

WEYL = np.uint32(0x9E3779B9)  # 2^32 / golden ratio
BITS = 24  # resolution of each uniform number


def lowbias32(x):
    """C. Wellons' 32-bit integer mixer (hash-prospector, "lowbias32")."""
    x = x ^ (x >> 16)
    x = x * np.uint32(0x7FEB352D)
    x = x ^ (x >> 15)
    x = x * np.uint32(0x846CA68B)
    return x ^ (x >> 16)


def key_words(key: jax.Array):
    """The two uint32 words of a JAX PRNG key (raw uint32[2] or typed)."""
    if jnp.issubdtype(key.dtype, jax.dtypes.prng_key):
        key = jax.random.key_data(key)
    key = key.astype(jnp.uint32)
    return key[..., 0], key[..., 1]


def signed_uniform(key: jax.Array, counter) -> jax.Array:
    """Uniform numbers in (-1, 1), one per uint32 `counter`, keyed by `key`: 2^24 equally spaced values,
    symmetric about 0 (the odd multiples of 2^-24), each exact in float32."""
    return _signed_uniform(*key_words(key), counter)


def _signed_uniform(k0, k1, counter):
    x = lowbias32(jnp.asarray(counter, jnp.uint32) * WEYL + k0)
    x = lowbias32(x ^ k1)
    odd = 2 * (x >> (32 - BITS)).astype(jnp.int32) + (1 - 2**BITS)
    return odd.astype(jnp.float32) * np.float32(2.0**-BITS)


def _counter(step, n_agents: int, n_inputs: int):
    """c = (step * n_agents + agent) * n_inputs + input, as [..., n_agents, n_inputs] for the steps given."""
    agent_input = jnp.arange(n_agents * n_inputs, dtype=jnp.uint32).reshape(n_agents, n_inputs)
    return jnp.asarray(step, jnp.uint32)[..., None, None] * np.uint32(n_agents * n_inputs) + agent_input


def sensor_noise(key: jax.Array, steps: int, n_agents: int, n_inputs: int, amplitude) -> jax.Array:
    """Uniform noise in (-amplitude, amplitude) for every step, agent and input neuron of one game:
    [steps, agents, inputs]."""
    return amplitude * signed_uniform(key, _counter(jnp.arange(steps, dtype=jnp.uint32), n_agents, n_inputs))


def at_step(keys: jax.Array, step, n_agents: int, n_inputs: int, amplitude) -> jax.Array:
    """The same numbers for one step of a batch of games, keys [..., 2] -> [agents, inputs, ...] (the batch
    trailing): `sensor_noise(keys[g], T, ...)[t]` equals `at_step(keys, t, ...)[..., g]` bit for bit."""
    k0, k1 = key_words(keys)
    c = _counter(step, n_agents, n_inputs).reshape(n_agents, n_inputs, *([1] * k0.ndim))
    return amplitude * _signed_uniform(k0, k1, c)
