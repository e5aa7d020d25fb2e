"""The elitist GA of paper section 3.1 as a state and a pure step, for S independent runs at once.

    state = init(seeds, config)                       # generation 0: random populations
    keys = generation_keys(state)                     # [S, 3]: the evaluation's noise, A's and B's mutations
    ev = evaluator(state.pops_a, state.pops_b, keys[:, 0])
    state, record = tell(state, keys, ev, config)     # selection, elites, the next populations, the metrics

`tell` holds all of the population-structure logic (paper section 4.1); the host loop (`tt_jax.run.evolve`)
only evaluates, archives, reports and handles signals. Randomness: one key per run; generation g uses
fold_in(evolution_key, g), split into the evaluation's noise and the two populations' mutations, so a resumed
run draws exactly what an uninterrupted one would have.

The GA knows a model only through its task (tt_jax.tasks): the genome size and initial genomes, the games'
scores and metrics, the fitness schedule and the genes' bounds. Functions that need it take `task`; None is
the task of the config (`tasks.of(config)`).
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np
import optax

from tt_jax import tasks
from tt_jax.config import GAParams, Sections
from tt_jax.protocol import Evaluation


class GAState(NamedTuple):
    """What the GA carries from one generation to the next, for S runs (leading axis S)."""

    generation: int  # g: generations done
    pops_a: np.ndarray  # [S, P, D]
    pops_b: np.ndarray  # [S, P, D] (the same array as pops_a for ga.structure = "one_population")
    evolution_keys: np.ndarray  # [S, 2]: generation g draws from fold_in(key, g)


class GenerationRecord(NamedTuple):
    """What the archive keeps of generation g, for S runs."""

    generation: int
    elites_a: np.ndarray  # [S, E, D], best first
    elites_b: np.ndarray
    fitness_a: np.ndarray  # [S, P], best first (the fitness the population was ranked by)
    fitness_b: np.ndarray
    metrics: list[dict]  # one line of metrics.jsonl per run


def mutation_schedule(params: GAParams) -> optax.Schedule:
    """sigma(generation) for the Gaussian mutation; constant by default."""
    if params.mutation_schedule == "linear":
        return optax.linear_schedule(params.mutation_sigma, params.mutation_sigma_end, params.mutation_schedule_steps)
    return optax.constant_schedule(params.mutation_sigma)


def rank(fitness: jax.Array) -> jax.Array:
    """Indices best first; ties keep population order, so ranking is deterministic."""
    return jnp.argsort(-fitness, stable=True)


def reproduce(key, elites: jax.Array, population: int, rate: float, sigma, bounds=None) -> jax.Array:
    """The next population [P, D]: the E elites unchanged, then P - E offspring.

    Offspring i copies elite i mod E (each elite gets an equal share of children, the best first when P - E
    is not a multiple of E); each of its genes is perturbed, with probability `rate`, by N(0, sigma^2), and
    clipped to `bounds` = (low, high) where the task's genes are bounded.
    """
    n_elites, size = elites.shape
    parents = elites[jnp.arange(population - n_elites) % n_elites]
    key_mask, key_noise = jax.random.split(key)
    mask = jax.random.bernoulli(key_mask, rate, parents.shape)
    noise = sigma * jax.random.normal(key_noise, parents.shape, elites.dtype)
    children = parents + jnp.where(mask, noise, 0.0)
    if bounds is not None:
        children = jnp.clip(children, *bounds)
    return jnp.concatenate([elites, children])


def run_keys(seed: int) -> tuple[jax.Array, jax.Array]:
    """(key for the initial populations, key that generation g folds its number into)."""
    root = jax.random.PRNGKey(seed)
    return jax.random.fold_in(root, 0), jax.random.fold_in(root, 1)


def initial_populations(seed: int, config: Sections, task=None) -> tuple[jax.Array, jax.Array]:
    task = task or tasks.of(config)
    key_a, key_b = jax.random.split(run_keys(seed)[0])
    P = config.ga.population
    pop_a, pop_b = task.random_genomes(key_a, P, config), task.random_genomes(key_b, P, config)
    return (pop_a, pop_a) if config.ga.structure == "one_population" else (pop_a, pop_b)


def init(seeds, config: Sections, generation: int = 0, pops=None, task=None) -> GAState:
    """The state of runs with these seeds: at generation 0 from their random populations, or, to resume, at
    `generation` with the populations `pops` = (pops_a, pops_b) [S, P, D] restored from their archives."""
    if pops is None:
        initial = [initial_populations(seed, config, task) for seed in seeds]
        pops = tuple(np.stack([np.asarray(p[i]) for p in initial]) for i in (0, 1))
    keys = np.stack([np.asarray(run_keys(seed)[1]) for seed in seeds])
    return GAState(int(generation), np.asarray(pops[0]), np.asarray(pops[1]), keys)


def generation_keys(state: GAState) -> np.ndarray:
    """[S, 3, 2]: each run's keys for generation g's noise and for the mutations of A and of B."""
    return np.stack([np.asarray(jax.random.split(jax.random.fold_in(k, state.generation), 3))
                     for k in state.evolution_keys])


def selection_fitness(ev: Evaluation, config: Sections, task=None) -> tuple[np.ndarray, np.ndarray]:
    """The fitness each population is ranked by, for the population structures of paper section 4.1:
    - two_populations (the paper's): F_a of eq. (7) for A, and likewise for B;
    - one_population: one population plays itself (A = B, self-play included); an agent's fitness is the
      mean of its F as player a and as player b;
    - same_genome: genome i carries both networks (A_i, B_i), which play only each other; its fitness is that
      pair's score (the task's `aligned_scores`; for turn-taking averaged over the episode lengths), the same
      for both halves, so they are selected together.
    """
    structure = config.ga.structure
    if structure == "one_population":
        f = (np.asarray(ev.fitness_a) + np.asarray(ev.fitness_b)) / 2
        return f, f
    if structure == "same_genome":
        f = (task or tasks.of(config)).aligned_scores(ev.games, config)
        return f, f
    return np.asarray(ev.fitness_a), np.asarray(ev.fitness_b)


def generation_metrics(ev: Evaluation, sigma: float, task=None) -> dict[str, float]:
    """The per-generation line of metrics.jsonl for one run (deterministic: no wall-clock figures): the GA's
    columns around the task's columns for the best pair (`task.metrics`; None: the turn-taking task's turn
    performances, switches, holds and shares)."""
    fa, fb = np.asarray(ev.fitness_a), np.asarray(ev.fitness_b)
    ia, ib = int(rank(ev.fitness_a)[0]), int(rank(ev.fitness_b)[0])
    return dict(
        best_fitness_a=fa[ia], best_fitness_b=fb[ib],
        mean_fitness_a=fa.mean(), mean_fitness_b=fb.mean(),
        **(task or tasks.TURN_TAKING).metrics(ev.games, ia, ib),
        mutation_sigma=sigma,
    )


def tell(state: GAState, keys: np.ndarray, ev: Evaluation, config: Sections,
         task=None) -> tuple[GAState, GenerationRecord]:
    """Generation g's evaluation [S, ...] of state's populations turned into the state of generation g + 1 and
    the record of generation g: rank by the structure's selection fitness, keep the elites, breed the rest.
    `keys` are `generation_keys(state)`, the same that drew the evaluation's noise (drawn once per generation)."""
    task = task or tasks.of(config)
    with jax.enable_x64(task.x64):  # the task's precision, wherever tell is called from
        return _tell(state, keys, ev, config, task)


def _tell(state: GAState, keys: np.ndarray, ev: Evaluation, config: Sections, task) -> tuple[GAState, GenerationRecord]:
    sigma = float(mutation_schedule(config.ga)(state.generation))
    rate, E, bounds = config.ga.mutation_rate, config.ga.elites, task.gene_bounds(config)
    scored_by = task.scored_by(state.generation, config)
    if scored_by is not config:  # a scheduled s2: the same games, re-scored with this generation's weight
        ev = task.score(ev.games, scored_by)
    fit_a, fit_b = selection_fitness(ev, scored_by, task)
    ev = ev._replace(fitness_a=fit_a, fitness_b=fit_b)
    breed = functools.partial(_next_generation, sigma=sigma, rate=rate, n_elites=E, bounds=bounds)
    elites_a, fit_a, pops_a = map(np.asarray, breed(state.pops_a, fit_a, keys[:, 1]))
    if config.ga.structure == "one_population":  # B is A: one population, bred once
        elites_b, fit_b, pops_b = elites_a, fit_a, pops_a
    else:  # same_genome: equal fitness ranks both halves alike, so a child's halves share their parent
        elites_b, fit_b, pops_b = map(np.asarray, breed(state.pops_b, fit_b, keys[:, 2]))
    metrics = [generation_metrics(jax.tree.map(lambda x: np.asarray(x)[i], ev), sigma, task)
               for i in range(len(state.evolution_keys))]
    record = GenerationRecord(state.generation, elites_a, elites_b, fit_a, fit_b, metrics)
    return state._replace(generation=state.generation + 1, pops_a=pops_a, pops_b=pops_b), record


@functools.partial(jax.jit, static_argnames=("n_elites", "bounds"))
def _next_generation(pops, fit, key, sigma, rate, n_elites: int, bounds=None):
    """(elites best first, fitness best first, next population), for every run: leading axis S."""
    return jax.vmap(lambda p, f, k: _breed(p, f, k, sigma, rate, n_elites, bounds))(pops, fit, key)


def _breed(pop, fit, key, sigma, rate, n_elites: int, bounds=None):
    order = rank(fit)
    elites = pop[order][:n_elites]
    return elites, fit[order], reproduce(key, elites, pop.shape[0], rate, sigma, bounds)
