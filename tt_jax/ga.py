"""The elitist GA of paper section 3.1: keep the best E of P, refill the rest with mutated copies of them."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import optax

from tt_jax.config import GAParams


def mutation_schedule(params: GAParams) -> optax.Schedule:
    """sigma(generation) for the Gaussian mutation; constant by default."""
    if params.mutation_schedule == "linear":
        return optax.linear_schedule(params.mutation_sigma, params.mutation_sigma_end, params.mutation_schedule_steps)
    return optax.constant_schedule(params.mutation_sigma)


def rank(fitness: jax.Array) -> jax.Array:
    """Indices best first; ties keep population order, so ranking is deterministic."""
    return jnp.argsort(-fitness, stable=True)


def reproduce(key, elites: jax.Array, population: int, rate: float, sigma) -> jax.Array:
    """The next population [P, D]: the E elites unchanged, then P - E offspring.

    Offspring i copies elite i mod E (each elite gets an equal share of children, the best first when P - E
    is not a multiple of E); each of its genes is perturbed, with probability `rate`, by N(0, sigma^2).
    """
    n_elites, size = elites.shape
    parents = elites[jnp.arange(population - n_elites) % n_elites]
    key_mask, key_noise = jax.random.split(key)
    mask = jax.random.bernoulli(key_mask, rate, parents.shape)
    noise = sigma * jax.random.normal(key_noise, parents.shape, elites.dtype)
    return jnp.concatenate([elites, parents + jnp.where(mask, noise, 0.0)])
