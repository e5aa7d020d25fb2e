"""A compact export of a run folder, small enough to commit: what the analyses read, without the resume states.

    EXPORT/export.json      format, the source run as the user named it, which generations are kept
    EXPORT/run.json         the source run's manifest (seed, engine, machines)
    EXPORT/config.json      the run's Config
    EXPORT/metrics.jsonl    every generation's metrics, as in the run (floats to float32 precision)
    EXPORT/best_pairs.npz   the best agent of A and of B of every `best_every`-th generation and of the last
    EXPORT/elites.npz       all elites and all fitness values of every `elites_every`-th generation and the last

`open_run` opens an export wherever it opens a run folder; an `Export` answers the same questions as a
`Run` (config, generations, elites, fitness, history) for the generations it keeps, and says which it keeps
when asked for another. It holds no resume state: a run is extended from its own folder.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tt_jax.run.archive import METRICS, ArchiveError, Run, read_config, read_manifest, read_metrics

FORMAT = "tt-jax-export"
VERSION = 1
MARK = "export.json"


def is_export(path) -> bool:
    return (Path(path) / MARK).exists()


def kept_generations(last: int, every: int) -> np.ndarray:
    """0, every, 2 every, ... and the last generation."""
    return np.union1d(np.arange(0, last + 1, every), [last]).astype(int)


def write_export(run: Run, out: Path, best_every: int = 10, elites_every: int = 100, source: str | None = None,
                 overwrite: bool = False) -> dict:
    """Write the export of `run` to folder `out`; returns its export.json. Refuses to write into a folder that
    holds anything but an earlier export (and into an export unless `overwrite`), so nothing else is lost."""
    out = Path(out)
    if best_every < 1 or elites_every < 1:
        raise ArchiveError("--best-every and --elites-every must be at least 1")
    if not len(run.generations):
        raise ArchiveError(f"{run.path} has no archived generation yet; let scripts/evolve.py run longer")
    if out.exists() and any(out.iterdir()):
        if not is_export(out):
            raise ArchiveError(f"{out} exists and is not an export; choose an empty or new --out folder")
        if not overwrite:
            raise ArchiveError(f"{out} already holds an export; pass --overwrite to replace it, or choose another --out")
    last = int(run.generations[-1])
    best_gens, elite_gens = kept_generations(last, best_every), kept_generations(last, elites_every)

    best = [run.elites(g) for g in best_gens]
    best_fitness = [run.fitness(g) for g in best_gens]
    elites = [run.elites(g) for g in elite_gens]
    fitness = [run.fitness(g) for g in elite_gens]
    history = run.history()

    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out / "best_pairs.npz", generations=best_gens,
                        genomes_a=np.stack([a[0] for a, _ in best]), genomes_b=np.stack([b[0] for _, b in best]),
                        fitness_a=np.float32([fa[0] for fa, _ in best_fitness]),
                        fitness_b=np.float32([fb[0] for _, fb in best_fitness]))
    np.savez_compressed(out / "elites.npz", generations=elite_gens,
                        elites_a=np.stack([a for a, _ in elites]), elites_b=np.stack([b for _, b in elites]),
                        fitness_a=np.stack([fa for fa, _ in fitness]), fitness_b=np.stack([fb for _, fb in fitness]))
    names = list(history)
    lines = []
    for i in range(len(history["generation"])):
        row = {n: (int(history[n][i]) if n == "generation" else float(f"{float(history[n][i]):.9g}")) for n in names}
        lines.append(json.dumps(row) + "\n")
    (out / METRICS).write_text("".join(lines))
    (out / "config.json").write_text(run.config.to_json() + "\n")
    (out / "run.json").write_text(json.dumps(read_manifest(run.path), indent=1) + "\n")
    info = dict(format=FORMAT, version=VERSION, source=str(run.path) if source is None else source,
                generations=last + 1, best_every=best_every, elites_every=elites_every)
    (out / MARK).write_text(json.dumps(info, indent=1) + "\n")
    return info


class Export:
    """An export opened for analysis, with the read side of `Run`'s interface. Use `open_run(path)`."""

    def __init__(self, path: Path):
        self.path = Path(path)
        try:
            self.info = json.loads((self.path / MARK).read_text())
            if self.info.get("format") != FORMAT:
                raise ValueError
            self.seed = int(read_manifest(self.path)["seed"])
            self.config = read_config(self.path)
            with np.load(self.path / "best_pairs.npz") as f:
                self._best = {k: f[k] for k in f.files}
            with np.load(self.path / "elites.npz") as f:
                self._elites = {k: f[k] for k in f.files}
        except ArchiveError:
            raise
        except (OSError, ValueError, KeyError, json.JSONDecodeError) as err:
            raise ArchiveError(f"{self.path} is not a readable tt-jax export ({type(err).__name__}: {err}); "
                               f"write it again with scripts/export.py") from None
        self._best_index = {int(g): i for i, g in enumerate(self._best["generations"])}
        self._elite_index = {int(g): i for i, g in enumerate(self._elites["generations"])}
        self.generations = np.array(sorted(set(self._best_index) | set(self._elite_index)))

    def _describe(self) -> str:
        i = self.info
        last = i["generations"] - 1
        return (f"it keeps the best pair every {i['best_every']} generations and all elites every "
                f"{i['elites_every']} (0, {i['best_every']}, ... and 0, {i['elites_every']}, ...), each with the last, "
                f"{last}; for any other, use the run folder {i['source']}")

    def check_generation(self, generation: int) -> None:
        if int(generation) not in self._best_index and int(generation) not in self._elite_index:
            raise ArchiveError(f"generation {generation} is not in the export {self.path}: {self._describe()}")

    def _kept(self, generation: int, elite_keys, best_keys) -> tuple[np.ndarray, np.ndarray]:
        """The pair of arrays kept for `generation`: from elites.npz where it keeps that generation (all of
        them), else from best_pairs.npz (the best one, as a leading axis of 1)."""
        self.check_generation(generation)
        g = int(generation)
        if g in self._elite_index:
            i = self._elite_index[g]
            return tuple(self._elites[k][i] for k in elite_keys)
        i = self._best_index[g]
        return tuple(self._best[k][i][None] for k in best_keys)

    def elites(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """All E elites ([E, D] each) where the export keeps them, else the best pair alone ([1, D] each)."""
        return self._kept(generation, ("elites_a", "elites_b"), ("genomes_a", "genomes_b"))

    def fitness(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """All P fitness values (best first) where the export keeps the elites, else the best one ([1])."""
        return self._kept(generation, ("fitness_a", "fitness_b"), ("fitness_a", "fitness_b"))

    def history(self) -> dict[str, np.ndarray]:
        """Every generation's metrics as arrays (the export keeps all of them)."""
        return read_metrics(self.path)

    def population(self):
        raise ArchiveError(f"{self.path} is an export and holds no resume state; resume the run folder "
                           f"{self.info['source']} instead")
