"""The registry of tasks: each task's name and where it lives (`"module:attribute"`), imported only when a config
first asks for it, so that the registry itself imports no model.

Tasks are entry points of the group `tt_jax.tasks` (`importlib.metadata`, as pytest finds its plugins): the
built-in models are declared in tt-jax's pyproject.toml, and another package declares its own model the same
way, with no edit to tt_jax (docs/extending.md). The attribute is a task (`tt_jax.protocol.Task`) or a class whose
call with no argument builds one. `register()` adds a task built at run time, as a test does.

The config file names its task (`"task": "perceptual_crossing"`); a config without one is the turn-taking
model's, so that every config and archive written before tasks existed still loads, byte for byte.
"""

from __future__ import annotations

import importlib
from importlib import metadata

from tt_jax.config import ConfigError, parse_json, read_text, Sections
from tt_jax.protocol import Task

GROUP = "tt_jax.tasks"
DEFAULT = "turn_taking"  # the task of a config that names none
# the built-in models as pyproject.toml declares them, for a checkout run without installing its metadata
BUILT_IN = {"turn_taking": "tt_jax.turn_taking.task:TurnTaking",
            "perceptual_crossing": "tt_jax.pce.task:PerceptualCrossing"}

_loaded: dict[str, Task] = {}  # the tasks imported so far, and those registered at run time


def declared() -> dict[str, tuple[str, str]]:
    """Every task that can be asked for: {name: ("module:attribute", the distribution that declares it)}."""
    out = {name: (target, "tt-jax") for name, target in BUILT_IN.items()}
    for point in metadata.entry_points(group=GROUP):
        out[point.name] = (point.value, point.dist.name if point.dist is not None else "an unnamed distribution")
    return out


def names() -> list[str]:
    return sorted(set(declared()) | set(_loaded))


def get(name: str) -> Task:
    """The task called `name`, imported the first time it is asked for (one line, ConfigError, if it is unknown or
    its module fails to import)."""
    if name in _loaded:
        return _loaded[name]
    found = declared().get(name)
    if found is None:
        raise ConfigError(f"unknown task {name!r}; known: {', '.join(names())} (a model of another package is an "
                          f"entry point of the group {GROUP!r}, docs/extending.md)")
    target, distribution = found
    module, _, attribute = target.partition(":")
    try:
        task = getattr(importlib.import_module(module), attribute)
        task = task() if isinstance(task, type) else task
    except Exception as err:  # any failure of a plugin's import is its author's to fix: say which and why
        raise ConfigError(f"the task {name!r} declared by {distribution} ({target}) does not load: "
                          f"{type(err).__name__}: {str(err).splitlines()[0] if str(err) else ''}") from None
    _loaded[name] = task
    return task


def register(task: Task) -> Task:
    """Add a task built at run time (a test's toy) to the registry: its configs then load, evolve, resume and
    export as the built-in ones do. A model of its own package is an entry point instead."""
    if task.name in _loaded and _loaded[task.name] is not task:
        raise ValueError(f"a task named {task.name!r} is registered already")  # a programming error
    _loaded[task.name] = task
    return task


def of(config) -> Task:
    """The task a config belongs to: a config's class comes from its task's module, so that task is loaded."""
    for task in list(_loaded.values()) + [get(name) for name in declared() if name not in _loaded]:
        if type(config) is task.config_class:
            return task
    raise TypeError(f"no task has config class {type(config).__name__}")  # a programming error


def config_from_dict(data) -> Sections:
    """A config of any task from its JSON object: `"task"` names it; none is the turn-taking model's."""
    if not isinstance(data, dict):
        raise ConfigError(f"config must be a JSON object, got {type(data).__name__}")
    name = data.get("task", DEFAULT)
    if not isinstance(name, str):
        raise ConfigError(f"a config's \"task\" is a task's name, got {name!r}; known: {', '.join(names())}")
    task = get(name)
    if name == DEFAULT:
        data = {k: v for k, v in data.items() if k != "task"}
    return task.config_class.from_dict(data)


def load_config(path) -> Sections:
    """A config file of any task (the bad-input contract: ConfigError with one line)."""
    return config_from_dict(parse_json(read_text(path)))


def __getattr__(attribute: str) -> Task:
    """`tasks.TURN_TAKING` and `tasks.PERCEPTUAL_CROSSING`: the built-in tasks, loaded when first named."""
    built_in = {"TURN_TAKING": "turn_taking", "PERCEPTUAL_CROSSING": "perceptual_crossing"}
    if attribute in built_in:
        return get(built_in[attribute])
    raise AttributeError(f"module {__name__!r} has no attribute {attribute!r}")


def study_plug(name: str, part: str = "plug"):
    """The study plug of the task called `name`: the module `<the task's package>.study.plug` (a model's folder,
    tt_jax/turn_taking/study/plug.py; the same for a model of another package), imported by name, so that the
    registry imports no model; `part="timing"`: its light sibling `study.timing` (what a seed's time is read
    from, without JAX). A model that is one module, not a package (the toy plugin), names its plug's module as its
    task's `study_plug` attribute, one module holding both parts. One line, ConfigError, where the model has none:
    its runs evolve, but a study of them cannot be registered or decided."""
    found = declared().get(name)
    if found is None and name not in _loaded:
        get(name)  # the unknown task's own message
    module = (found[0] if found else type(_loaded[name]).__module__).partition(":")[0]
    package = module.rpartition(".")[0]
    target = f"{package}.study.{part}" if package else getattr(get(name), "study_plug", None)
    if target is None:
        raise ConfigError(f"the model {name!r} has no study plug (its module {module} names none in its task's "
                          f"study_plug): its runs cannot be a study yet (docs/extending.md)")
    try:
        return importlib.import_module(target)
    except ModuleNotFoundError as err:
        if err.name not in (target, f"{package}.study"):
            raise
        raise ConfigError(f"the model {name!r} has no study plug ({target}): its runs cannot be a study yet (a "
                          f"model becomes studyable by that module, docs/extending.md)") from None
