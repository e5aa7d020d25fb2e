import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.turn_taking.config import NetworkParams, VehicleParams
from tt_jax.turn_taking.model import network


def test_paper_genome_size():
    assert network.genome_size(NetworkParams()) == 158


def test_unflatten_layout_is_contiguous_and_in_order():
    params = NetworkParams()
    genome = jnp.arange(network.genome_size(params), dtype=jnp.float32)
    w = network.unflatten(genome, params)
    assert w.w.shape == (3, 10) and w.w_context.shape == (3, 10) and w.u.shape == (10, 5)
    assert float(w.w[0, 0]) == 0 and float(w.b3[-1]) == 157
    flat = np.concatenate([np.ravel(x) for x in w])
    np.testing.assert_array_equal(flat, np.arange(158))


def test_step_outputs_in_range_and_context_recurrent():
    params, vehicle = NetworkParams(), VehicleParams()
    genomes = network.random_genomes(jax.random.PRNGKey(1), 50, params)
    y = jnp.array([0.2, 0.5, 0.9])
    for genome in genomes:
        weights = network.unflatten(genome * 5, params)
        out = network.step(weights, y, network.initial_context(params), params, vehicle)
        assert abs(float(out.f1)) <= vehicle.force_max and abs(float(out.f2)) <= vehicle.force_max
        assert bool(jnp.all((out.prediction >= 0) & (out.prediction <= 1)))
    # the context of step t changes the output of step t + 1
    weights = network.unflatten(genomes[0], params)
    first = network.step(weights, y, network.initial_context(params), params, vehicle)
    second = network.step(weights, y, first.context, params, vehicle)
    other = network.step(weights, y, jnp.zeros(3), params, vehicle)
    assert float(second.f1) != float(other.f1)
