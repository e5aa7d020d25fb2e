"""A generation's evaluation for one config: its task's games compiled once, split over `jax.devices()`, and
scored on the host. Model-free: the task (`tt_jax.tasks.of(config)`) plays and scores; this module only
compiles, places the arrays (`tt_jax.placement`) and scopes float64 to the tasks that need it."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from jax.sharding import Mesh

from tt_jax import placement, tasks
from tt_jax.protocol import Evaluation


def default_mesh() -> Mesh:
    """All devices of the default backend on one axis, "games"."""
    return Mesh(np.array(jax.devices()), ("games",))


class Evaluator:
    """A generation's evaluation for one config, the games compiled once and split over `jax.devices()`.

    Call with (pop_a [P, D], pop_b, key), or with (pops_a [S, P, D], pops_b, keys [S]) for S runs at once.
    `task` (tt_jax.protocol.Task) plays and scores the games; None: the config's own task. A task that needs
    float64 (`task.x64`) is compiled and called inside `jax.enable_x64`.
    `traces` counts how often JAX had to trace the games (it stays 1 while the shapes stay the same)."""

    def __init__(self, config, mesh: Mesh | None = None, task=None):
        self.config = config
        self.mesh = default_mesh() if mesh is None else mesh
        self.task = tasks.of(config) if task is None else task
        self.traces = 0
        self._games = jax.jit(self._traced)

    def _traced(self, pops_a, pops_b, keys):
        self.traces += 1  # runs only while JAX traces, never on a cached call
        return self.task.play_generation(pops_a, pops_b, keys, self.config, self.mesh)

    def __call__(self, pops_a, pops_b, keys) -> Evaluation:
        if self.task.x64:
            with jax.enable_x64(True):
                return self._evaluate(pops_a, pops_b, keys)
        return self._evaluate(pops_a, pops_b, keys)

    def _evaluate(self, pops_a, pops_b, keys) -> Evaluation:
        single = jnp.ndim(pops_a) == 2
        if single:
            pops_a, pops_b, keys = pops_a[None], pops_b[None], keys[None]
        pops_a, pops_b, keys = (placement.global_input(x, self.mesh) for x in (pops_a, pops_b, keys))
        games = jax.tree.map(placement.to_host, self._games(pops_a, pops_b, keys))
        ev = self.task.score(games, self.config)
        return jax.tree.map(lambda x: np.asarray(x[0]), ev) if single else jax.tree.map(np.asarray, ev)
