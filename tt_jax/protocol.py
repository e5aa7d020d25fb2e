"""What a task is to the engine: the protocol every model's task follows (`Task`) and the record its score
returns (`Evaluation`). The layer every task stands on: the GA, the run loop and the archive see a model only
through these; each model writes its task in its own folder (`tt_jax/turn_taking/task.py`,
`tt_jax/pce/task.py`), and the registry (`tt_jax.tasks`) names them.

A task (gymnax's environment, evosax's problem) gives
- its config class (a `tt_jax.config.Sections`, with a `ga` section of `GAParams`) and its genome size;
- `random_genomes`: generation 0's genomes, and `gene_bounds`: the interval mutated genes are clipped to
  (None: unbounded);
- `play_generation(pops_a, pops_b, keys, config, mesh)`: every game that generation's selection needs, for
  S runs at once, as one traced function (`tt_jax.run.evaluator.Evaluator` compiles it once);
- `score(games, config)`: the `Evaluation` (each agent's fitness and the games), on the host;
  `aligned_scores(games, config)`: the score of pair (A_i, B_i) for the "same_genome" structure;
- `scored_by(generation, config)`: the config a generation is ranked by (a fitness schedule; else config);
- `metrics(games, ia, ib)`: the task's columns of metrics.jsonl for the best pair (ia, ib) of one run;
- `x64`: whether its games need float64 (`jax.enable_x64` is scoped to the task's run, so a float32 task is
  computed exactly as without the task layer).
"""

from __future__ import annotations

from typing import Any, NamedTuple, Protocol

import numpy as np


class Evaluation(NamedTuple):
    fitness_a: Any  # each agent of population A's fitness [..., P] (the turn-taking model's F_a, eq. 7)
    fitness_b: Any  # [..., P]
    games: Any  # the task's summaries of the games, each field [..., P_a, P_b, ...]


class Task(Protocol):
    name: str
    config_class: type
    x64: bool

    def genome_size(self, config) -> int: ...
    def random_genomes(self, key, n: int, config): ...
    def gene_bounds(self, config) -> tuple[float, float] | None: ...
    def play_generation(self, pops_a, pops_b, keys, config, mesh=None): ...
    def score(self, games, config) -> Evaluation: ...
    def aligned_scores(self, games, config) -> np.ndarray: ...
    def scored_by(self, generation: int, config): ...
    def metrics(self, games, ia: int, ib: int) -> dict[str, float]: ...
