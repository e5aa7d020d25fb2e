"""The toolkit's published runs (pub_data/CS1, pub_data/CS2 at 6840b13), as committed in
tt_jax/data/pce_pub_data/ (shipped in the package), and their replay in tt-jax.

Follows pyevolver 0.7.0 pyevolver/evolution.py (`Evolution.run`, `sort_population_on_performance`,
`save_to_file`: an evo_NNNN.json holds the populations as evaluated, `population_unsorted`, their performances
sorted best first, `performances`, and `population_sorted_indexes`, where entry r is the unsorted index of the
r-th best) and pce/simulation.py `Simulation.set_genotype_populations` / `evaluate` with pce/run_from_dir.py
`run_simulation_from_dir` (self-pairing: both agents of pair i carry genotype i of the one population; two
populations: pair i is genotype i of each; every agent of a pair is given the pair's performance, so
population 0's entries say everything).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import NamedTuple

import numpy as np

from tt_jax import data
from tt_jax.config import ConfigError
from tt_jax.pce.batch.evaluate import evaluate_pairs
from tt_jax.pce.config import PCEParams
from tt_jax.pce.model.dynamics import genotype_size

# shipped in the package (a Traversable: read, never opened as a path, so that any install serves it)
FIXTURE_DIR = data.files("pce_pub_data")
TOOLKIT = "https://github.com/oist/ecsu-cnru-pce-simulation"
TOOLKIT_COMMIT = "6840b13e682d07d9e3bf9f293b11d6e9a0848482"  # tag 1.0.0


class PublishedRun(NamedTuple):
    name: str  # the run's folder in the toolkit, e.g. pub_data/CS2/pce_distance_min_2p_2a_1n_2o_noshuffle/seed_003
    params: PCEParams
    genotypes_a: np.ndarray  # [pairs, G]: agent 0 of each pair, in the order the toolkit evaluated them
    genotypes_b: np.ndarray  # [pairs, G]: agent 1
    recorded: np.ndarray  # [pairs]: the performance the toolkit recorded for each pair, same order


class Replay(NamedTuple):
    name: str
    ours: np.ndarray  # [pairs]
    recorded: np.ndarray  # [pairs]
    max_abs_diff: float


def _readable(where):
    """A path given as text or a path, as a Path; a packaged resource (a Traversable) as it is."""
    return Path(where) if isinstance(where, (str, os.PathLike)) else where


def load_run(path) -> PublishedRun:
    """One fixture file (see the folder's README.md), a path or a packaged resource; anything malformed is a
    one-line ConfigError."""
    path = _readable(path)
    try:
        data = json.loads(path.read_text())
    except OSError as err:
        raise ConfigError(f"cannot read {path}: {err.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path} is not valid JSON ({err}); restore it from git") from None
    try:
        return _parse(data)
    except ConfigError as err:
        raise ConfigError(f"{path}: {err}") from None


def load_runs(folder=FIXTURE_DIR) -> list[PublishedRun]:
    """Every run of a fixture folder (a path or a packaged resource): its *.json files, by name."""
    folder = _readable(folder)
    if not folder.is_dir():
        raise ConfigError(f"no fixture folder {folder}; pass the folder holding the published runs' JSON files")
    files = sorted((f for f in folder.iterdir() if f.name.endswith(".json")), key=lambda f: f.name)
    if not files:
        raise ConfigError(f"no published runs (*.json) in {folder}")
    return [load_run(f) for f in files]


def from_toolkit_run(folder, generation: int | None = None) -> dict:
    """A fixture record from a toolkit run folder (simulation.json and evo_NNN.json of `generation`, by default
    the last, as run_from_dir picks it): how the committed files were made. num_cores (how many processes
    evaluated) is left out; it changes nothing."""
    folder = Path(folder)
    sim = json.loads((folder / "simulation.json").read_text())
    evos = {int(f.stem.split("_")[1]): f for f in folder.glob("evo_*.json")}
    if not evos or (generation is not None and generation not in evos):
        raise ConfigError(
            f"no evo_*.json of generation {generation} in {folder}" if evos else f"no evo_*.json in {folder}"
        )
    evo = json.loads(evos[max(evos) if generation is None else generation].read_text())
    sim.pop("num_cores", None)
    return {"simulation": sim, "generation": evo["generation"],
            "population_unsorted": evo["population_unsorted"],
            "population_sorted_indexes": evo["population_sorted_indexes"][0],
            "performances": evo["performances"][0]}


def replay(run: PublishedRun) -> Replay:
    ours = evaluate_pairs(run.params, run.genotypes_a, run.genotypes_b).performance
    return Replay(run.name, ours, run.recorded, float(np.max(np.abs(ours - run.recorded))))


def _parse(data) -> PublishedRun:
    if not isinstance(data, dict):
        raise ConfigError(f"must be a JSON object, got {type(data).__name__}")
    keys = {"source", "simulation", "generation", "population_unsorted", "population_sorted_indexes", "performances"}
    if set(data) != keys:
        missing, extra = sorted(keys - set(data)), sorted(set(data) - keys)
        raise ConfigError(f"missing key {missing[0]!r}" if missing else f"unknown key {extra[0]!r}")
    sim = data["simulation"]
    params = PCEParams.from_toolkit(sim)
    name = data["source"].get("run") if isinstance(data["source"], dict) else None
    if not isinstance(name, str):
        raise ConfigError("source.run must name the run's folder in the toolkit")
    pops = _array(data["population_unsorted"], "population_unsorted", 3, float)
    order = _array(data["population_sorted_indexes"], "population_sorted_indexes", 1, int)
    perfs = _array(data["performances"], "performances", 1, float)
    num_pop, size, genes = pops.shape
    if genes != genotype_size(params.agent.num_neurons):
        raise ConfigError(f"genotypes have {genes} genes, {params.agent.num_neurons} neurons need "
                          f"{genotype_size(params.agent.num_neurons)}")
    self_pairing = sim.get("self_pairing", False)
    if self_pairing and num_pop == 1:
        genotypes_a = genotypes_b = pops[0]
    elif not self_pairing and num_pop == 2:
        genotypes_a, genotypes_b = pops
    else:
        raise ConfigError(f"{num_pop} population(s) with self_pairing {self_pairing}: only one self-paired "
                          "population or two populations are supported (not a split population)")
    if len(order) != size or sorted(order.tolist()) != list(range(size)):
        raise ConfigError(f"population_sorted_indexes must be a permutation of 0..{size - 1}")
    if len(perfs) != size:
        raise ConfigError(f"performances has {len(perfs)} entries for {size} pairs")
    recorded = np.empty(size)
    recorded[order] = perfs  # performances[r] belongs to the pair at unsorted index order[r]
    return PublishedRun(name, params, genotypes_a, genotypes_b, recorded)


def _array(value, name: str, ndim: int, kind) -> np.ndarray:
    try:
        out = np.array(value, dtype=np.float64 if kind is float else np.int64)
    except (TypeError, ValueError, OverflowError):
        raise ConfigError(f"{name} must be a {ndim}-d array of numbers") from None
    if out.ndim != ndim or out.size == 0 or (kind is float and not np.all(np.isfinite(out))):
        raise ConfigError(f"{name} must be a non-empty {ndim}-d array of finite numbers, got shape {list(out.shape)}")
    if kind is int and not all(isinstance(v, int) and not isinstance(v, bool) for v in value):
        raise ConfigError(f"{name} must hold whole numbers")
    return out
