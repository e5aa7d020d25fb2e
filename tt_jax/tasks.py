"""Tasks: what the GA, the run loop and the archive need to know of a model, and nothing more.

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

import jax.numpy as jnp
import numpy as np
import optax

from tt_jax.batch import evaluate
from tt_jax.config import Config, ConfigError, FitnessParams, Sections, parse_json, read_text
from tt_jax.model import fitness, network
from tt_jax.pce.config import PCEConfig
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


# ---- the turn-taking model (Iizuka & Ikegami 2004) ----

def s2_schedule(params: FitnessParams) -> optax.Schedule:
    """s2(generation): constant by default; "linear" holds s2 until s2_schedule_begin, then moves it to s2_end
    over s2_schedule_steps generations (e.g. turn-taking first, then prediction)."""
    if params.s2_schedule == "linear":
        return optax.linear_schedule(params.s2, params.s2_end, params.s2_schedule_steps, params.s2_schedule_begin)
    return optax.constant_schedule(params.s2)


def fitness_at(generation: int, config: Config) -> Config:
    """The config that generation g is scored by: its (constant) s2 under the s2 schedule, and its F_predict form
    under the stage (`fitness.stage_form` from `fitness.stage_begin` on). Unscheduled, unstaged: config itself."""
    f = config.fitness
    changes = {}
    if f.s2_schedule != "constant":
        changes.update(s2=float(s2_schedule(f)(generation)), s2_schedule="constant")
    if f.stage_form != "none":
        changes.update(stage_form="none", predict_form=f.stage_form if generation >= f.stage_begin else f.predict_form)
    return config.replace(fitness=changes) if changes else config


class TurnTaking:
    """The paper's two vehicles: every P x P pairing at every episode length, with sensor noise."""

    name = "turn_taking"
    config_class = Config
    x64 = False

    def genome_size(self, config: Config) -> int:
        return network.genome_size(config.network)

    def random_genomes(self, key, n: int, config: Config):
        return network.random_genomes(key, n, config.network)

    def gene_bounds(self, config: Config):
        return None  # weights are unbounded (the paper's mutation adds Gaussian noise)

    def play_generation(self, pops_a, pops_b, keys, config: Config, mesh=None):
        return evaluate.play_generation(pops_a, pops_b, keys, config, mesh)

    def score(self, games, config: Config) -> evaluate.Evaluation:
        return evaluate.score(games, config)

    def aligned_scores(self, games, config: Config) -> np.ndarray:
        return np.diagonal(np.asarray(evaluate.pair_scores(games, config)), axis1=-2, axis2=-1)

    def scored_by(self, generation: int, config: Config) -> Config:
        return fitness_at(generation, config)

    def metrics(self, games, ia: int, ib: int) -> dict[str, float]:
        tp = np.asarray(jnp.mean(fitness.turn_performance(games), axis=-1))  # [P_a, P_b], as Evaluation's
        pair = type(games)(*(None if x is None else np.asarray(x)[ia, ib] for x in games))
        return dict(
            turn_performance_a=tp[ia].mean(),  # the best A against all of B
            turn_performance_b=tp[:, ib].mean(),
            pair_turn_performance=tp[ia, ib],  # best A against best B, mean over episode lengths
            pair_switches=pair.switches.mean(),
            pair_mean_hold=np.mean(fitness.mean_hold(pair)),
            pair_turn_share_a=np.mean(fitness.turn_share_a(pair)),
        )


TURN_TAKING = TurnTaking()
PERCEPTUAL_CROSSING = PerceptualCrossing()
TASKS = {task.name: task for task in (TURN_TAKING, PERCEPTUAL_CROSSING)}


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
