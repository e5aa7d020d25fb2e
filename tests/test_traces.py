"""The compiled entry points trace once per shape: new genomes, keys, noise or perturbations of the same shape
reuse the compiled program (jumanji's pattern: chex.assert_max_traces around the function under jax.jit)."""


import chex
import jax
import jax.numpy as jnp
import pytest

from tt_jax.turn_taking.analysis import lyapunov, virtual
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.model import game, network

from conftest import tiny_config

CONFIG = tiny_config()


def counted(entry, static_argnames):
    """`entry` (a jax.jit function) re-jitted around chex's trace counter: raises on a second trace."""
    chex.clear_trace_counter()
    return jax.jit(chex.assert_max_traces(entry.__wrapped__, n=1), static_argnames=static_argnames)


def genomes(n, seed):
    return network.random_genomes(jax.random.PRNGKey(seed), n, CONFIG.network)


def test_game_play_traces_once():
    play = counted(game.play, ("params", "steps", "record"))
    for seed in range(3):
        g = genomes(2, seed)
        jax.block_until_ready(play(g[0], g[1], jax.random.PRNGKey(seed), CONFIG, 20, 0.05 * seed))


def test_replay_traces_once():
    play_pairs = counted(replay.play_pairs, ("config", "steps", "record"))
    for seed in range(3):
        g = genomes(8, seed)
        jax.block_until_ready(play_pairs(g[:4], g[4:], jax.random.split(jax.random.PRNGKey(seed), 4),
                                         jnp.full(4, 0.01 * seed), CONFIG, 20))


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_lyapunov_traces_once():
    exponent = counted(lyapunov._game_lyapunov, ("config", "steps", "transient"))
    for seed in range(3):
        g = genomes(4, seed)
        jax.block_until_ready(exponent(g[:2], g[2:], jax.random.split(jax.random.PRNGKey(seed), 2), CONFIG, 20, 5))


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_virtual_traces_once():
    batch = counted(virtual._batch, ("config", "steps", "repeats", "targets"))
    for seed in range(3):
        g = genomes(4, seed)
        keys = jax.random.split(jax.random.PRNGKey(seed), 2)
        jax.block_until_ready(batch(g[:2], g[2:], keys, jnp.asarray([5, 10]), jnp.asarray([0.5 * seed, 1.0]),
                                    jnp.float32(20.0), jnp.int32(2 + seed), CONFIG, 20, 2, ("trail", "senses")))


def test_the_counter_does_fail_on_a_retrace():
    """The guard itself: a new static value (another game length) is a second trace, and chex says so."""
    play = counted(game.play, ("params", "steps", "record"))
    g = genomes(2, 0)
    play(g[0], g[1], jax.random.PRNGKey(0), CONFIG, 20)
    with pytest.raises(AssertionError):
        play(g[0], g[1], jax.random.PRNGKey(0), CONFIG, 21)
