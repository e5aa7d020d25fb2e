"""The turn-taking model (Iizuka & Ikegami 2004) as a task of the engine (tt_jax.tasks): what the GA, the run
loop and the archive need of it, and its fitness schedule.

A generation plays every P x P pairing at every episode length, with sensor noise (`tt_jax.turn_taking.batch.evaluate`);
an agent's fitness is eq. (7) over its partners, computed on the host (`evaluate.score`). A generation is
ranked by the config `fitness_at` gives it: its s2 under the s2 schedule, its F_predict form under the stage.

This module sits in the task layer, above the batch layer it calls (as `tt_jax/pce/task.py` does beside the
perceptual crossing model); nothing of `tt_jax/turn_taking/model/` imports it.
"""

from __future__ import annotations

import jax.numpy as jnp
import numpy as np
import optax

from tt_jax.protocol import Evaluation
from tt_jax.turn_taking.batch import evaluate
from tt_jax.turn_taking.config import Config, FitnessParams
from tt_jax.turn_taking.model import fitness, network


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

    def score(self, games, config: Config) -> Evaluation:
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
