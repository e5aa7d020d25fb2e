"""The run folder's plain files, which a run and its export (tt_jax.run.export) both hold: run.json (format,
version, seed), config.json and metrics.jsonl, their readers, and the error every reader of a run raises.
tt_jax.run.archive builds the run folder on them and re-exports every name here.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tt_jax import tasks
from tt_jax.config import ConfigError, Sections

FORMAT = "tt-jax-run"
VERSION = 1
METRICS = "metrics.jsonl"
# the generation a run has reached, archived or not: {"generation": g, "generations": G}, rewritten each generation
# by the writing process (its mtime says when); `tt_jax.study.progress` reads it without JAX
PROGRESS = "progress.json"


class ArchiveError(Exception):
    """A run folder that cannot be used as asked; the message says what is wrong and how to fix it."""


def write_atomic(path: Path, text: str) -> None:
    """Write a file whole or not at all (a temporary file beside it, then renamed): a crash or a full disk leaves
    the earlier file as it was, and no temporary file behind."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_text(text)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def is_run(path) -> bool:
    return (Path(path) / "run.json").exists()


def read_manifest(path: Path) -> dict:
    try:
        manifest = json.loads((path / "run.json").read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise ArchiveError(f"{path} is not a readable tt-jax run ({err}); pass a folder made by tt-jax evolve")
    if manifest.get("format") != FORMAT or manifest.get("version") != VERSION:
        raise ArchiveError(
            f"{path} holds a run of format {manifest.get('format')!r} version {manifest.get('version')!r}; "
            f"this tt-jax reads {FORMAT!r} version {VERSION}"
        )
    return manifest


def read_config(path: Path) -> Sections:
    """The run's config, of whichever task made it (tt_jax.tasks)."""
    try:
        return tasks.load_config(path / "config.json")
    except ConfigError as err:
        raise ArchiveError(f"{path}/config.json: {err}")


def read_metrics(path: Path, limit: int | None = None) -> dict[str, np.ndarray]:
    """PATH/metrics.jsonl as one array per column, its first `limit` lines (all without a limit)."""
    rows = [json.loads(line) for line in (Path(path) / METRICS).read_text().splitlines()][:limit]
    names = rows[0].keys() if rows else ["generation"]
    return {name: np.array([row[name] for row in rows]) for name in names}
