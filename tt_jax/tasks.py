"""Tasks: what the GA, the run loop and the archive need to know of a model, and nothing more.

This module holds the protocol a task follows (`Task`) and the registry of tasks (`TASKS`); each model writes
its task beside itself: `tt_jax/model/task.py` the turn-taking model's, `tt_jax/pce/task.py` perceptual
crossing's. A new model is its folder and its entry here (its task's import, and its instance in `TASKS`).

A task (gymnax's environment, evosax's problem) gives
- its config class (a `tt_jax.config.Sections`, with a `ga` section of `GAParams`) and its genome size;
- `random_genomes`: generation 0's genomes, and `gene_bounds`: the interval mutated genes are clipped to
  (None: unbounded);
- `play_generation(pops_a, pops_b, keys, config, mesh)`: every game that generation's selection needs, for
  S runs at once, as one traced function (the `Evaluator` of `tt_jax.batch.evaluate` compiles it once);
- `score(games, config)`: the `Evaluation` (each agent's fitness and the games), on the host;
  `aligned_scores(games, config)`: the score of pair (A_i, B_i) for the "same_genome" structure;
- `scored_by(generation, config)`: the config a generation is ranked by (a fitness schedule; else config);
- `metrics(games, ia, ib)`: the task's columns of metrics.jsonl for the best pair (ia, ib) of one run;
- `x64`: whether its games need float64 (`jax.enable_x64` is scoped to the task's run, so a float32 task is
  computed exactly as without the task layer).

The config file names its task (`"task": "perceptual_crossing"`); a config without one is the turn-taking
model's, so that every config and archive written before tasks existed still loads, byte for byte.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from tt_jax.batch import evaluate
from tt_jax.config import ConfigError, Sections, parse_json, read_text
from tt_jax.model.task import TurnTaking
from tt_jax.pce.task import PerceptualCrossing


class Task(Protocol):
    name: str
    config_class: type
    x64: bool

    def genome_size(self, config) -> int: ...
    def random_genomes(self, key, n: int, config): ...
    def gene_bounds(self, config) -> tuple[float, float] | None: ...
    def play_generation(self, pops_a, pops_b, keys, config, mesh=None): ...
    def score(self, games, config) -> evaluate.Evaluation: ...
    def aligned_scores(self, games, config) -> np.ndarray: ...
    def scored_by(self, generation: int, config): ...
    def metrics(self, games, ia: int, ib: int) -> dict[str, float]: ...


# the registry: one task per model, each imported above from its model's folder
TASKS = {task.name: task for task in (TurnTaking(), PerceptualCrossing())}
TURN_TAKING = TASKS["turn_taking"]  # also the task of a config that names none
PERCEPTUAL_CROSSING = TASKS["perceptual_crossing"]


def of(config) -> Task:
    """The task a config belongs to."""
    for task in TASKS.values():
        if type(config) is task.config_class:
            return task
    raise TypeError(f"no task has config class {type(config).__name__}")  # a programming error


def config_from_dict(data) -> Sections:
    """A config of any task from its JSON object: `"task"` names it; none is the turn-taking model's."""
    if not isinstance(data, dict):
        raise ConfigError(f"config must be a JSON object, got {type(data).__name__}")
    name = data.get("task", TURN_TAKING.name)
    if name not in TASKS:
        raise ConfigError(f"unknown task {name!r}; known: {', '.join(TASKS)}")
    if name == TURN_TAKING.name:
        data = {k: v for k, v in data.items() if k != "task"}
    return TASKS[name].config_class.from_dict(data)


def load_config(path) -> Sections:
    """A config file of any task (the bad-input contract: ConfigError with one line)."""
    return config_from_dict(parse_json(read_text(path)))
