"""A model of another package is a plugin (docs/extending.md): the toy task of tests/fixtures/toy_plugin (tt-line,
two agents on a line that must meet, written against the protocol alone) is found through its `tt_jax.tasks`
entry point by `scripts/evolve.py`, with no import of it anywhere, and evolved, resumed byte for byte and exported
by the unchanged engine. In-process, the same task registered at run time goes through the GA, the run loop, the
archive, resume and export; an unknown task and a plugin that fails to import are one line each."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tt_jax import tasks
from tt_jax.config import ConfigError
from tt_jax.run.archive import open_run
from tt_jax.run.evolve import evolve
from tt_jax.run.export import write_export


PLUGIN = Path(__file__).resolve().parent / "fixtures" / "toy_plugin"
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(PLUGIN))
from tt_line import LineConfig, LineMeeting  # noqa: E402  (the plugin's module, for the in-process tests)

tasks.register(LineMeeting())  # a task built at run time: the in-process tests below need no install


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


# --- the same model as a plugin, through the command line ------------------------------------------------------

def installed(site: Path, name: str, module_source: str | None, entry: str) -> None:
    """A distribution on `site` that importlib.metadata finds, as `pip install` leaves one: its module and a
    .dist-info with METADATA and entry_points.txt."""
    if module_source is not None:
        (site / "tt_line.py").write_text(module_source)
    info = site / f"{name.replace('-', '_')}-0.1.0.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1.0\n")
    (info / "entry_points.txt").write_text(f"[tt_jax.tasks]\n{entry}\n")


def script(name, *args, site: Path, cwd: Path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")])}
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / f"{name}.py"), *map(str, args)], cwd=cwd, env=env,
                       capture_output=True, text=True, timeout=600)
    return r.returncode, r.stdout, r.stderr


@pytest.mark.slow
def test_the_toy_plugin_evolves_resumes_and_exports_through_the_command_line(line_run, tmp_path):
    site = tmp_path / "site"
    site.mkdir()
    installed(site, "tt-line", (PLUGIN / "tt_line.py").read_text(), "line_meeting = tt_line:LineMeeting")
    (tmp_path / "toy.json").write_text(json.dumps({"task": "line_meeting"}))
    code, out, err = script("evolve", "--config", "toy.json", "--seed", "3", "--out", "run", "--no-progress",
                            site=site, cwd=tmp_path)
    assert code == 0, err
    assert archived(tmp_path / "run") == archived(line_run)  # the plugin's run is the in-process one
    code, _, err = script("evolve", "--config", "toy.json", "--seed", "3", "--out", "cut", "--generations", "17",
                          "--no-progress", site=site, cwd=tmp_path)
    assert code == 0, err
    code, _, err = script("evolve", "--resume", "--out", "cut", "--generations", "30", "--no-progress", site=site,
                          cwd=tmp_path)
    assert code == 0, err
    assert archived(tmp_path / "cut") == archived(line_run)
    code, _, err = script("export", "run", "--out", "export", "--best-every", "5", "--elites-every", "10", site=site,
                          cwd=tmp_path)
    assert code == 0, err
    assert list(open_run(tmp_path / "export").elite_generations) == [0, 10, 20, 29]


@pytest.mark.slow
def test_an_unknown_task_and_a_plugin_that_fails_to_import_are_one_line_each(tmp_path):
    site = tmp_path / "site"
    site.mkdir()
    installed(site, "tt-broken", None, "broken = tt_no_such_module:Task")
    (tmp_path / "unknown.json").write_text(json.dumps({"task": "line_meting"}))
    (tmp_path / "broken.json").write_text(json.dumps({"task": "broken"}))
    for config, words in (("unknown.json", "unknown task 'line_meting'; known: broken, perceptual_crossing, "
                                           "turn_taking"),
                          ("broken.json", "the task 'broken' declared by tt-broken (tt_no_such_module:Task) does not "
                                          "load: ModuleNotFoundError")):
        code, _, err = script("evolve", "--config", config, "--out", "run", site=site, cwd=tmp_path)
        assert code == 2 and len(err.strip().splitlines()) == 1 and words in err, err
        assert not (tmp_path / "run").exists()


def test_the_registry_imports_no_model_until_asked():
    code = ("import sys; from tt_jax import tasks; assert not any(m.startswith(('tt_jax.turn_taking', 'tt_jax.pce')) "
            "for m in sys.modules), sorted(sys.modules); print(tasks.names())")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "turn_taking" in r.stdout, r.stderr
