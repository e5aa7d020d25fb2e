"""The JAX engine against the plain NumPy reference, for the same genomes, forces and noise."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import game, network, reference, vehicle

INTEGRATORS = pytest.mark.parametrize("integrator", ["rk4", "exact"])  # the reference is textbook RK4


@INTEGRATORS
def test_vehicle_matches_reference_for_the_same_forces(integrator):
    CONFIG = Config().replace(vehicle={"integrator": integrator})
    rng = np.random.default_rng(0)
    n = 64
    state = np.stack([rng.uniform(-50, 50, n), rng.uniform(-50, 50, n), rng.uniform(-3, 3, n),
                      rng.uniform(-10, 10, n), rng.uniform(-1, 1, n)])
    ours = vehicle.VehicleState(*(jnp.asarray(s, jnp.float32) for s in state))
    advance = jax.jit(lambda s, a, b: vehicle.advance(s, a, b, CONFIG.vehicle))
    for step in range(20):
        f1, f2 = rng.uniform(-5, 5, n), rng.uniform(-5, 5, n)
        state = reference.advance(state, f1, f2, CONFIG)
        ours = advance(ours, jnp.asarray(f1, jnp.float32), jnp.asarray(f2, jnp.float32))
    for i, name in enumerate(vehicle.VehicleState._fields):
        np.testing.assert_allclose(np.array(getattr(ours, name)), state[i], rtol=1e-4, atol=2e-3, err_msg=name)


@INTEGRATORS
@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_games_match_reference_before_chaos_sets_in(integrator):
    CONFIG = Config().replace(vehicle={"integrator": integrator})
    n, steps = 16, 40
    genomes = network.random_genomes(jax.random.PRNGKey(3), 2 * n, CONFIG.network)
    keys = jax.random.split(jax.random.PRNGKey(4), n)
    noise = np.asarray(jax.vmap(lambda k: game.sensor_noise(k, steps, 0.05))(keys))
    ours = jax.vmap(lambda a, b, z: game.rollout(a, b, z, CONFIG, record=True))(genomes[:n], genomes[n:],
                                                                                 jnp.asarray(noise))
    ref = reference.play(np.asarray(genomes[:n]), np.asarray(genomes[n:]), noise, CONFIG)
    np.testing.assert_allclose(np.array(ours.a.x), ref["xa"], atol=1e-2)
    np.testing.assert_allclose(np.array(ours.b.y), ref["yb"], atol=1e-2)
    np.testing.assert_allclose(np.array(ours.prediction_error_a), ref["prediction_error_a"], atol=1e-4)
    agree = np.mean(np.array(ours.turn_a) == ref["turn_a"].astype(bool))
    assert agree > 0.99
