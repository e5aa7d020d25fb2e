"""A third model is one folder and one line (docs/extending.md): a deliberately small task, two agents on a line
that must meet, written here against the protocol alone (tt_jax.protocol), registered with one line, and evolved
by the unchanged engine: the GA, the run loop, the archive, resume and export."""

from __future__ import annotations

from dataclasses import dataclass, field

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax import tasks
from tt_jax.config import ConfigError, GAParams, Sections, validate_ga
from tt_jax.protocol import Evaluation
from tt_jax.run.archive import open_run
from tt_jax.run.evolve import evolve
from tt_jax.run.export import write_export


# --- the model: its config, its equations, its task ----------------------------------------------------------

@dataclass(frozen=True)
class LineParams:
    start: float = 1.0  # A starts at -start, B at +start
    dt: float = 0.1
    steps: int = 50


@dataclass(frozen=True)
class LineConfig(Sections):
    task: str = "line_meeting"
    line: LineParams = field(default_factory=LineParams)
    ga: GAParams = field(default_factory=lambda: GAParams(population=8, elites=2, generations=30,
                                                          checkpoint_every=10))

    @classmethod
    def validate(cls, config) -> None:
        def need(ok, message):
            if not ok:
                raise ConfigError(message)
        need(config.line.steps >= 1, f"line.steps must be >= 1, got {config.line.steps}")
        validate_ga(config.ga, need)


def meet(a, b, line: LineParams):
    """One game: each agent moves at tanh(w0 (x_other - x_self) + w1); the closeness 1 / (1 + final distance)."""
    def step(x, _):
        xa, xb = x
        va = jnp.tanh(a[..., 0] * (xb - xa) + a[..., 1])
        vb = jnp.tanh(b[..., 0] * (xa - xb) + b[..., 1])
        return (xa + line.dt * va, xb + line.dt * vb), None
    start = jnp.full(jnp.broadcast_shapes(a.shape, b.shape)[:-1], line.start)
    (xa, xb), _ = jax.lax.scan(step, (-start, start), None, length=line.steps)
    return 1.0 / (1.0 + jnp.abs(xa - xb))


class LineMeeting:
    name, config_class, x64 = "line_meeting", LineConfig, False

    def genome_size(self, config):
        return 2

    def random_genomes(self, key, n, config):
        return np.asarray(jax.random.uniform(key, (n, 2), jnp.float32, -1.0, 1.0))

    def gene_bounds(self, config):
        return None

    def play_generation(self, pops_a, pops_b, keys, config, mesh=None):
        return meet(pops_a[:, :, None, :], pops_b[:, None, :, :], config.line)  # every pairing [S, P, P]

    def score(self, games, config):
        games = np.asarray(games)
        return Evaluation(fitness_a=games.mean(axis=-1), fitness_b=games.mean(axis=-2), games=games)

    def aligned_scores(self, games, config):
        return np.diagonal(np.asarray(games), axis1=-2, axis2=-1)

    def scored_by(self, generation, config):
        return config

    def metrics(self, games, ia, ib):
        return dict(pair_closeness=float(np.asarray(games)[ia, ib]))


tasks.register(LineMeeting())  # the one line


# --- the unchanged engine evolves it -------------------------------------------------------------------------

def archived(path):
    run = open_run(path)
    data = {"config": run.config.to_dict(), "metrics": (path / "metrics.jsonl").read_bytes()}
    for g in run.generations:
        data[int(g)] = [x.tobytes() for x in (*run.elites(g), *run.fitness(g))]
    return data


@pytest.fixture(scope="module")
def line_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("line") / "run"
    evolve(path, config=LineConfig(), seed=3)
    return path


def test_the_toy_model_evolves_through_the_engine(line_run):
    run = open_run(line_run)
    assert isinstance(run.config, LineConfig) and list(run.generations) == list(range(30))
    first, last = run.best_fitness(0), run.best_fitness(29)
    assert last[0] > first[0] and last[0] > 0.9  # they learn to meet: closeness near 1
    assert run.history()["pair_closeness"][-1] > 0.9
    with pytest.raises(ConfigError, match="line.steps"):
        tasks.config_from_dict({"task": "line_meeting", "line": {"steps": 0}})


def test_a_resumed_toy_run_is_the_uninterrupted_one(line_run, tmp_path):
    evolve(tmp_path / "run", config=LineConfig().replace(ga={"generations": 17}), seed=3)
    evolve(tmp_path / "run", resume=True, generations=30)
    assert archived(tmp_path / "run") == archived(line_run)


def test_the_toy_run_exports_and_reopens(line_run, tmp_path):
    write_export(open_run(line_run), tmp_path / "export", best_every=5, elites_every=10, source="runs/line")
    export, run = open_run(tmp_path / "export"), open_run(line_run)
    assert export.config == run.config and list(export.elite_generations) == [0, 10, 20, 29]
    for g in export.elite_generations:
        for x, y in zip(export.elites(g), run.elites(g)):
            np.testing.assert_array_equal(x, y)
