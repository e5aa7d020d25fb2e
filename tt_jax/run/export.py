"""A compact export of a run folder, small enough to commit: what the analyses read, without the resume states.

    EXPORT/export.json      format, the source run as the user named it, which generations are kept
    EXPORT/run.json         the source run's manifest (seed, engine, machines)
    EXPORT/config.json      the run's Config
    EXPORT/metrics.jsonl    every generation's metrics, as in the run (floats to float32 precision)
    EXPORT/best_pairs.npz   the best agent of A and of B of every `best_every`-th generation and of the last
    EXPORT/elites.npz       all elites and all fitness values of every `elites_every`-th generation and the last

`open_run` opens an export wherever it opens a run folder; an `Export` answers the same questions as a
`Run` (config, generations, best_pair, best_fitness, elites, fitness, history) for the generations it keeps, and
says which it keeps when asked for another: the best pair of every kept generation, but the elites and fitness
values only of `elite_generations` (elites of another generation are refused, never answered with the best
pair alone). It holds no resume state: a run is extended from its own folder.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tt_jax.run import files
from tt_jax.run.files import ArchiveError, METRICS, read_config, read_manifest, read_metrics

FORMAT = "tt-jax-export"
VERSION = 1
MARK = "export.json"
INFO_KEYS = ("source", "generations", "best_every", "elites_every")  # of export.json, beside format and version
BEST_KEYS = ("generations", "genomes_a", "genomes_b", "fitness_a", "fitness_b")  # of best_pairs.npz
ELITE_KEYS = ("generations", "elites_a", "elites_b", "fitness_a", "fitness_b")  # of elites.npz


def is_export(path) -> bool:
    return (Path(path) / MARK).exists()


def kept_generations(last: int, every: int) -> np.ndarray:
    """0, every, 2 every, ... and the last generation."""
    return np.union1d(np.arange(0, last + 1, every), [last]).astype(int)


def listing(generations) -> str:
    """Generations for a message: all of a few, else the first three and the last."""
    g = [int(x) for x in generations]
    return ", ".join(map(str, g)) if len(g) <= 4 else f"{g[0]}, {g[1]}, {g[2]}, ..., {g[-1]}"


def write_export(run, out: Path, best_every: int = 10, elites_every: int = 100, source: str | None = None,
                 overwrite: bool = False) -> dict:
    """Write the export of `run` (an opened run folder, tt_jax.run.archive.Run) to folder `out`; returns its
    export.json. Refuses to write into a folder that holds anything but an earlier export (and into an export
    unless `overwrite`), so nothing else is lost."""
    out = Path(out)
    if best_every < 1 or elites_every < 1:
        raise ArchiveError("--best-every and --elites-every must be at least 1")
    if not len(run.generations):
        raise ArchiveError(f"{run.path} has no archived generation yet; let tt-jax evolve run longer")
    if out.exists() and any(out.iterdir()):
        if not is_export(out):
            raise ArchiveError(f"{out} exists and is not an export; choose an empty or new --out folder")
        if not overwrite:
            raise ArchiveError(
                f"{out} already holds an export; pass --overwrite to replace it, or choose another --out"
            )
    last = int(run.generations[-1])
    best_gens, elite_gens = kept_generations(last, best_every), kept_generations(last, elites_every)

    best = [run.best_pair(g) for g in best_gens]
    best_fitness = [run.best_fitness(g) for g in best_gens]
    elites = [run.elites(g) for g in elite_gens]
    fitness = [run.fitness(g) for g in elite_gens]
    history = run.history()

    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out / "best_pairs.npz", generations=best_gens,
                        genomes_a=np.stack([a for a, _ in best]), genomes_b=np.stack([b for _, b in best]),
                        fitness_a=np.float32([fa for fa, _ in best_fitness]),
                        fitness_b=np.float32([fb for _, fb in best_fitness]))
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
    """An export opened for analysis, with the read side of `Run`'s interface. Use `open_run(path)`.

    Everything but metrics.jsonl is read when it opens, and a file that is missing, unreadable or lacks one of
    the keys the analyses read is refused then, in one line (ArchiveError) naming the file and the key."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.info = self._json(MARK)
        if self.info.get("format") != FORMAT:
            self._refuse(f"{MARK} is not a tt-jax export's (format {self.info.get('format')!r}, not {FORMAT!r})")
        self._require(MARK, self.info, INFO_KEYS)
        manifest = self._json("run.json")
        if (manifest.get("format"), manifest.get("version")) != (files.FORMAT, files.VERSION):
            self._refuse(f"run.json holds format {manifest.get('format')!r} version {manifest.get('version')!r}, "
                         f"not {files.FORMAT!r} version {files.VERSION}")
        self._require("run.json", manifest, ("seed",))
        try:
            self.seed = int(manifest["seed"])
        except (TypeError, ValueError):
            self._refuse(f"run.json's 'seed' is {manifest['seed']!r}, not a whole number")
        if not (self.path / "config.json").is_file():
            self._refuse("config.json is missing")
        try:
            self.config = read_config(self.path)
        except ArchiveError as err:
            self._refuse(f"config.json is unreadable ({err})")
        except ValueError as err:  # any other damage the config reader lets through, worded the same way
            self._refuse(f"config.json is unreadable ({type(err).__name__}: {err})")
        if not (self.path / METRICS).is_file():
            self._refuse(f"{METRICS} is missing")
        self._best_arrays = self._arrays("best_pairs.npz", BEST_KEYS)
        self._elites = self._arrays("elites.npz", ELITE_KEYS)
        self._best_index = {int(g): i for i, g in enumerate(self._best_arrays["generations"])}
        self._elite_index = {int(g): i for i, g in enumerate(self._elites["generations"])}
        self.generations = np.array(sorted(set(self._best_index) | set(self._elite_index)))

    def _refuse(self, what: str):
        """Raise the one-line ArchiveError of a damaged export: what is wrong, and how to write it again."""
        source = self.info.get("source") if isinstance(getattr(self, "info", None), dict) else None
        run = source if isinstance(source, str) else "RUN"
        what = " ".join(str(what).split())  # one line, whatever the underlying error printed
        raise ArchiveError(f"{self.path} is not a readable tt-jax export: {what}; write it again from its run "
                           f"folder with tt-jax export {run} --out {self.path} --overwrite") from None

    def _json(self, name: str) -> dict:
        try:
            data = json.loads((self.path / name).read_text())
        except FileNotFoundError:
            self._refuse(f"{name} is missing")
        except (OSError, ValueError) as err:  # json.JSONDecodeError and UnicodeDecodeError are ValueErrors
            self._refuse(f"{name} is unreadable ({type(err).__name__}: {err})")
        if not isinstance(data, dict):
            self._refuse(f"{name} holds a {type(data).__name__}, not an object")
        return data

    def _require(self, name: str, data, keys) -> None:
        missing = [k for k in keys if k not in data]
        if missing:
            self._refuse(
                f"{name} has no {', '.join(map(repr, missing))} (it holds {', '.join(map(repr, data)) or 'nothing'})"
            )

    def _arrays(self, name: str, keys) -> dict[str, np.ndarray]:
        """All arrays of the export's file `name`, which must hold `keys`."""
        try:
            with np.load(self.path / name) as f:
                arrays = {k: f[k] for k in f.files}
        except FileNotFoundError:
            self._refuse(f"{name} is missing")
        except Exception as err:  # a damaged file: zipfile, zlib, pickle and format errors, not only OSError
            self._refuse(f"{name} is unreadable ({type(err).__name__}: {err})")
        self._require(name, arrays, keys)
        return arrays

    def _describe(self) -> str:
        i = self.info
        last = i["generations"] - 1
        return (f"it keeps the best pair every {i['best_every']} generations and all elites every "
                f"{i['elites_every']} (0, {i['best_every']}, ... and 0, {i['elites_every']}, ...), each with the last, "
                f"{last}; for any other, use the run folder {i['source']}")

    @property
    def elite_generations(self) -> np.ndarray:
        """The generations whose elites and fitness values are all kept (elites.npz)."""
        return np.array(sorted(self._elite_index), dtype=int)

    @property
    def best_pair_generations(self) -> np.ndarray:
        """The generations whose best pair is kept: best_pairs.npz's and elites.npz's (all of them)."""
        return self.generations

    def check_generation(self, generation: int) -> None:
        if int(generation) not in self._best_index and int(generation) not in self._elite_index:
            raise ArchiveError(f"generation {generation} is not in the export {self.path}: {self._describe()}")

    def check_elites(self, generation: int) -> None:
        """Refuse, in one line, a generation whose elites the export does not keep: a measure of the elites
        asked for such a generation would otherwise measure the best pair alone (one genome per population)."""
        self.check_generation(generation)
        if int(generation) not in self._elite_index:
            raise ArchiveError(
                f"generation {generation} of the export {self.path} keeps only the best pair, not the elites and "
                f"fitness values: those are kept at generations {listing(self.elite_generations)} (every "
                f"{self.info['elites_every']} generations and the last: choose them with --generations "
                f"step:{self.info['elites_every']}); for any other, use the run folder {self.info['source']}")

    def elites(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """All E elites ([E, D] each, best first) of a generation whose elites the export keeps; any other is
        refused (check_elites): its best pair alone is `best_pair`."""
        self.check_elites(generation)
        i = self._elite_index[int(generation)]
        return self._elites["elites_a"][i], self._elites["elites_b"][i]

    def fitness(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """All P fitness values ([P] each, best first) of a generation whose elites the export keeps; any other
        is refused (check_elites): its best fitness values are `best_fitness`."""
        self.check_elites(generation)
        i = self._elite_index[int(generation)]
        return self._elites["fitness_a"][i], self._elites["fitness_b"][i]

    def _best(self, generation: int, keys, elite_keys):
        """The best entry of A and of B: from best_pairs.npz where it keeps the generation, else the first of
        elites.npz (an export whose elites_every is not a multiple of best_every)."""
        self.check_generation(generation)
        g = int(generation)
        if g in self._best_index:
            return tuple(self._best_arrays[k][self._best_index[g]] for k in keys)
        return tuple(self._elites[k][self._elite_index[g]][0] for k in elite_keys)

    def best_pair(self, generation: int) -> tuple[np.ndarray, np.ndarray]:
        """The best genome of A and of B ([D] each) of any kept generation."""
        return self._best(generation, ("genomes_a", "genomes_b"), ("elites_a", "elites_b"))

    def best_fitness(self, generation: int) -> tuple[float, float]:
        """The best fitness of A and of B of any kept generation."""
        fa, fb = self._best(generation, ("fitness_a", "fitness_b"), ("fitness_a", "fitness_b"))
        return float(fa), float(fb)

    def history(self) -> dict[str, np.ndarray]:
        """Every generation's metrics as arrays (the export keeps all of them; a file cut short is refused, not
        read as a shorter run)."""
        try:
            history = read_metrics(self.path)
        except FileNotFoundError:
            self._refuse(f"{METRICS} is missing")
        except (OSError, ValueError, KeyError, TypeError, AttributeError) as err:
            self._refuse(f"{METRICS} is unreadable ({type(err).__name__}: {err})")
        if len(history["generation"]) != self.info["generations"]:
            self._refuse(f"{METRICS} holds {len(history['generation'])} generations' lines, not the "
                         f"{self.info['generations']} of the run")
        return history

    def population(self):
        raise ArchiveError(f"{self.path} is an export and holds no resume state; resume the run folder "
                           f"{self.info['source']} instead")
