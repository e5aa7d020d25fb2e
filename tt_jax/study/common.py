"""What every analysis shares: reading and writing numbers (in one canonical order) and figures, and the per-seed
reuse cache. Choosing archived generations and their best pairs is the archive's (`tt_jax.run.select`)."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from tt_jax.run.archive import write_atomic


def cell(text) -> str:
    """A markdown table cell: `|` escaped, so that a cell cannot end early and shift its row's columns."""
    return str(text).replace("|", "\\|")


def fmt(x, digits: int = 3) -> str:
    """A number as the tables print it; None or nan (undefined) as —."""
    return "—" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.{digits}g}"


def to_jsonable(value):
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (np.floating, float)):
        return None if not np.isfinite(value) else float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def write_results(out: Path, name: str, numbers: dict, figure=None) -> list[Path]:
    """OUT/name.json (and OUT/name.png); returns the paths written."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{name}.json"]
    write_atomic(paths[0], json.dumps(to_jsonable(numbers), indent=1))
    if figure is not None:
        paths.append(write_figure(out, name, figure))
    return paths


def write_figure(out: Path, name: str, figure) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{name}.png"
    figure.savefig(path, dpi=110, bbox_inches="tight")
    return path


def figure(*args, figsize=None, **kwargs):
    """(figure, axes) like `plt.subplots`, but a bare `matplotlib.figure.Figure`: no pyplot, no backend chosen,
    nothing registered globally, so an analysis imported in a notebook leaves the notebook's plotting as it was
    (show one there with `display(fig)`); saving draws it with Agg."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*args, **kwargs)


def canonical(numbers):
    """`numbers` in the one order every analysis reads: each mapping keyed by whole numbers (generations, seeds)
    in increasing order, each list of rows by generation. Applied where per-seed files are read and written
    (`read_numbers`, and the writers), so a mean over a mapping's values, a bootstrap over rows, depends on
    the values only, not on the order a file was written or edited in; the analyses sort nothing again."""
    if isinstance(numbers, dict):
        items = [(k, canonical(v)) for k, v in numbers.items()]
        if items and all(str(k).lstrip("-").isdigit() for k, _ in items):
            items.sort(key=lambda kv: int(kv[0]))
        return dict(items)
    if isinstance(numbers, list):
        rows = [canonical(v) for v in numbers]
        if rows and all(isinstance(r, dict) and isinstance(r.get("generation"), int) for r in rows):
            rows.sort(key=lambda r: r["generation"])
        return rows
    return numbers


def read_numbers(file: Path) -> dict:
    """A per-seed file's numbers in canonical order; {} where there is none yet."""
    file = Path(file)
    return canonical(json.loads(file.read_text())) if file.exists() else {}


def measured_file(file: Path, sha: str, *, key: str, path: Path, measure, seed: int, under: str, what) -> dict:
    """A seed's numbers: reused from `file` when it was measured under the same plan (or addendum, `sha` under
    `key`) from the same run path, else measured (`measure()`) and written atomically; each said in one line
    (`what` of the numbers), which the durations benchmark reads."""
    kept = read_numbers(file)
    if kept.get(key) == sha and kept.get("run") == str(path):
        print(f"seed {seed}: reused {file}", flush=True)
        return kept["numbers"]
    start = time.perf_counter()
    numbers = canonical(to_jsonable(measure()))
    file.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(file, json.dumps({key: sha, "run": str(path), "numbers": numbers}))
    print(f"seed {seed}: measured {what(numbers)} under {under} in {time.perf_counter() - start:.0f} s", flush=True)
    return numbers
