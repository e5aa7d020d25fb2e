"""The registry of tasks (`TASKS`): one line per model, each task imported from its model's folder. A new model
is its folder and its line here (docs/extending.md); what a task is, the protocol, is `tt_jax.protocol`.

The config file names its task (`"task": "perceptual_crossing"`); a config without one is the turn-taking
model's, so that every config and archive written before tasks existed still loads, byte for byte.
"""

from __future__ import annotations

from tt_jax.config import ConfigError, parse_json, read_text, Sections
from tt_jax.pce.task import PerceptualCrossing
from tt_jax.protocol import Task
from tt_jax.turn_taking.task import TurnTaking


# the registry: one task per model, each imported above from its model's folder
TASKS = {task.name: task for task in (TurnTaking(), PerceptualCrossing())}
TURN_TAKING = TASKS["turn_taking"]  # also the task of a config that names none
PERCEPTUAL_CROSSING = TASKS["perceptual_crossing"]


def register(task: Task) -> Task:
    """Add a model's task from outside tt_jax to the registry (a study's own model, a test's toy): its configs
    then load, evolve, resume and export as the built-in ones do. A built-in model is a line of TASKS instead."""
    if task.name in TASKS and TASKS[task.name] is not task:
        raise ValueError(f"a task named {task.name!r} is registered already")  # a programming error
    TASKS[task.name] = task
    return task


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
