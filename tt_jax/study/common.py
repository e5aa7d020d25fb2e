"""What every analysis shares: choosing archived generations, the best pair, reading and writing numbers (in one
canonical order) and figures."""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from tt_jax.run.archive import ArchiveError, Run, write_atomic


def parse_generations(text: str, run: Run) -> list[int]:
    """Archived generations from 'last', 'all', '0,100,2000', 'step:S' (every S-th generation: the archived
    multiples of S), 'spread:K' (K evenly spaced among the archived ones, first and last included) or 'A-B:S'
    (A to B in steps of S). Every one must be archived (a run folder archives every generation; an export
    keeps some, and says which). The old 'every:K' meant spread:K but read as step:K, and so it is refused."""
    archived = np.asarray(run.generations)
    n = len(archived)
    if n == 0:
        raise ArchiveError(f"{run.path} has no archived generation yet; let tt-jax evolve run longer")
    text = text.strip()
    if text.startswith("every:"):
        raise ArchiveError(f"--generations {text}: 'every:K' is no longer accepted (it meant K evenly spaced, not "
                           f"every K-th); write step:S for the archived multiples of S or spread:K for K evenly "
                           f"spaced among the archived ones, first and last included")
    try:
        if text == "last":
            gens = [int(archived[-1])]
        elif text == "all":
            gens = archived.tolist()
        elif text.startswith("step:"):
            s = int(text[len("step:"):])
            if s < 1:
                raise ValueError
            gens = [int(g) for g in archived if g % s == 0]
        elif text.startswith("spread:"):
            k = int(text[len("spread:"):])
            if k < 1:
                raise ValueError
            gens = sorted(set(archived[np.linspace(0, n - 1, min(k, n)).round().astype(int)].tolist()))
        elif "-" in text and ":" in text:
            span, step = text.split(":")
            low, high = (int(x) for x in span.split("-"))
            if int(step) < 1 or high < low:
                raise ValueError
            gens = list(range(low, high + 1, int(step)))
        else:
            gens = [int(x) for x in text.split(",")]
    except ValueError:
        raise ArchiveError(f"--generations: expected 'last', 'all', 'step:S', 'spread:K', 'A-B:S' or a list like "
                           f"0,100,2000; got {text!r}") from None
    for g in gens:
        run.check_generation(g)
    return [int(g) for g in gens]


def elite_generations(generations, run: Run) -> list[int]:
    """`generations` (chosen with parse_generations), each of which must hold all elites (an export keeps them
    more sparsely than the best pair): a measure of the elites refuses, in one line, what it cannot measure."""
    for g in generations:
        run.check_elites(g)
    return [int(g) for g in generations]


def best_pairs(run: Run, generations) -> tuple[np.ndarray, np.ndarray]:
    """The best agent of A and of B at each generation: ([G, D], [G, D])."""
    pairs = [run.best_pair(g) for g in generations]
    return np.stack([a for a, _ in pairs]), np.stack([b for _, b in pairs])


def cell(text) -> str:
    """A markdown table cell: `|` escaped, so that a cell cannot end early and shift its row's columns."""
    return str(text).replace("|", "\\|")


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
