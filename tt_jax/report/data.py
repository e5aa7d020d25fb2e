"""The numbers of a run's report, as plain JSON-ready values: the per-generation history, the analyses found in
the run's analysis folder, and the best pair's game of each chosen generation, replayed noise-free and with the
evolution's noise in one vmapped call. `collect` dispatches on the run's task: a perceptual crossing run's games
are its best pairs' trials on the ring (`tt_jax.report.ring`)."""

from __future__ import annotations

import json
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax import tasks
from tt_jax.pce.batch import trace
from tt_jax.report import ring
from tt_jax.run import select
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.model import fitness

# Fixed-point scales of what the page stores: positions to 0.1 distance units, headings to 1 mrad, prediction
# errors (0 to 3: three inputs in [0, 1]) to 0.001. Whole numbers, delta-coded where they change slowly,
# compress far better than floats (sizes: tt_jax/data/benchmarks/report.json).
POSITION_SCALE, HEADING_SCALE, ERROR_SCALE = 10, 1000, 1000

# The history's columns, grouped into the overview's plots; any other numeric column gets a plot of its own.
HISTORY_PLOTS = {
    "Fitness": ("best_fitness_a", "best_fitness_b", "mean_fitness_a", "mean_fitness_b"),
    "Turn performance": ("turn_performance_a", "turn_performance_b", "pair_turn_performance"),
    "Best pair's role switches": ("pair_switches",),
}


def rounded(values, digits: int = 4) -> list:
    """Floats to `digits` significant digits (None where not finite): enough for a curve, a third of the text."""
    return [float(f"{v:.{digits}g}") if np.isfinite(v) else None for v in np.asarray(values, np.float64)]


def history(run, plots_of: dict = HISTORY_PLOTS) -> dict:
    """The overview's curves: generation numbers and, per plot of `plots_of` (title: columns), its series from
    metrics.jsonl."""
    h = run.history()
    columns = [k for k in h if k != "generation" and np.issubdtype(np.asarray(h[k]).dtype, np.number)]
    # A column that never changes (e.g. a constant mutation sigma) is one number, not a plot.
    constant = {c: float(h[c][0]) for c in columns if len(h[c]) and np.all(h[c] == h[c][0])}
    plots = {title: [c for c in names if c in h] for title, names in plots_of.items()}
    grouped = {c for names in plots.values() for c in names}
    plots.update({c.replace("_", " "): [c] for c in columns if c not in grouped and c not in constant})
    return dict(
        generation=np.asarray(h.get("generation", [])).tolist(),
        constant=constant,
        plots=[dict(title=t, series=[dict(name=c, y=rounded(h[c])) for c in cs]) for t, cs in plots.items() if cs],
    )


# --- the analyses: each JSON in the analysis folder becomes panels (line plots, label strips, heat maps, tables)

def lines(title, x, series: dict, xlabel, ylabel, **extra) -> dict:
    return dict(kind="lines", title=title, x=rounded(x, 6), xlabel=xlabel, ylabel=ylabel,
                series=[dict(name=k, y=rounded(v)) for k, v in series.items()], **extra)


def table(title, rows: dict) -> dict:
    return dict(
        kind="table", title=title, rows=[[k, v if isinstance(v, str) else json.dumps(v)] for k, v in rows.items()]
    )


# The coupled pair's exponent and each agent's own, driven by its partner's recorded trail (where classify has them).
EXPONENTS = ("lyapunov", "lambda_a_given_b", "lambda_b_given_a")


def classify_panels(d: dict) -> list[dict]:
    gens, pairs = d["generations"], d["pairs"]
    return [dict(kind="labels", title="classify.json: regular / chaotic / no turn-taking", x=gens,
                 labels=[p["label"] for p in pairs], categories=["regular", "chaotic", "no turn-taking"]),
            lines("classify.json: largest Lyapunov exponents of the best pair", gens,
                  {k: [p.get(k) for p in pairs] for k in EXPONENTS if k in pairs[0]}, "generation",
                  "exponent per step", hline=d.get("lambda_threshold"))]


def noise_panels(d: dict) -> list[dict]:
    tp = np.asarray(d["mean_turn_performance"], np.float64)  # [generations, levels]
    return [lines("noise.json: turn performance against sensor noise", d["levels"],
                  {f"gen {g}": tp[i] for i, g in enumerate(d["generations"])}, "noise amplitude",
                  "mean turn performance")]


def coupling_panels(d: dict) -> list[dict]:
    return [dict(kind="heatmap", title="coupling.json: best A of one generation with best B of another",
                 x=d["generations_b"], y=d["generations_a"], z=[rounded(r) for r in d["turn_performance"]],
                 xlabel="B's generation", ylabel="A's generation", zlabel="turn performance")]


def generic_panels(name: str, d: dict) -> list[dict]:
    """Any other analysis: numeric lists as long as its generations (one level of nesting looked into) as curves
    over generations; scalars and small records as a table."""
    gens = d.get("generations")
    flat = {}
    for k, v in d.items():
        if k in ("options", "run"):
            continue
        flat.update({f"{k}.{j}": w for j, w in v.items()} if isinstance(v, dict) else {k: v})
    plain = lambda x: x is None or isinstance(x, (int, float, str, bool))
    numeric = lambda v: (
        isinstance(v, list) and v and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    )
    series = {k: v for k, v in flat.items() if gens and len(gens) > 1 and numeric(v) and len(v) == len(gens)
              and k != "generations"}
    scalars = {k: v for k, v in flat.items() if k not in series and k != "generations" and
               (plain(v) or isinstance(v, list) and len(v) <= 8 and all(map(plain, v)))}
    panels = [lines(f"{name}.json", gens, series, "generation", "")] if series else []
    if gens is not None:
        scalars = {"generations": f"{len(gens)}: {gens[0]}..{gens[-1]}" if len(gens) > 8 else gens, **scalars}
    return panels + ([table(f"{name}.json", scalars)] if scalars else [])


CONVERTERS = {"classify": classify_panels, "noise": noise_panels, "coupling": coupling_panels}


def analyses(folder: Path) -> tuple[list[dict], list[str]]:
    """(panels, notes) from every NAME.json in `folder`; a file that cannot be read or shown is a note, not an
    error, so one odd file never costs the whole report."""
    panels, notes = [], []
    for path in sorted(Path(folder).glob("*.json")) if Path(folder).is_dir() else []:
        name = path.stem
        try:
            d = json.loads(path.read_text())
            panels += CONVERTERS.get(name, lambda d: generic_panels(name, d))(d)
        except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError) as err:
            notes.append(f"{path.name} left out: {type(err).__name__}: {err}")
    return panels, notes


# --- the player's games -------------------------------------------------------------------------------------

def delta_coded(values, scale) -> list[int]:
    """Fixed-point values (x scale, rounded) as their first value and then step-to-step differences. Rounding
    before differencing keeps the page's running sum exact: no drift."""
    q = np.round(np.asarray(values, np.float64) * scale).astype(np.int64)
    return np.diff(q, prepend=0).tolist()


def noise_keys(generations, noise_seed: int):
    """One noise key per generation, from the generation's number: a game's noise does not depend on which other
    generations share the report."""
    root = jax.random.PRNGKey(noise_seed)
    return jnp.stack([jax.random.fold_in(root, g) for g in generations])


def play(run, generations, steps: int, noise_seed: int):
    """The best pair of each generation, noise-free (first G games) and with the run's sensor noise (last G),
    in one vmapped call: (trace, holder, switched), fields [2G, steps]."""
    config = run.config
    a, b = select.best_pairs(run, generations)
    G = len(generations)
    keys = noise_keys(generations, noise_seed)
    amps = jnp.concatenate([jnp.zeros(G), jnp.full(G, config.game.sensor_noise)]).astype(jnp.float32)
    trace = replay.play_pairs(np.concatenate([a, a]), np.concatenate([b, b]), jnp.concatenate([keys, keys]), amps,
                              config, steps, record=True)
    holder, switched, _ = jax.vmap(lambda ta, tb: fitness.turn_holder(ta, tb, config.game.min_turn_hold))(
        trace.turn_a, trace.turn_b)
    return trace, np.asarray(holder), np.asarray(switched)


def encode_game(trace, holder, switched, i: int, config) -> dict:
    """Game i of the batch for the page. Positions and headings have steps + 1 entries, the start first; per-step
    records (flags, errors) have `steps`, record t being the step that ends at position t + 1."""
    g = config.game
    track = lambda s, x0, y0, h0: dict(
        x=delta_coded(np.r_[x0, np.asarray(s.x[i])], POSITION_SCALE),
        y=delta_coded(np.r_[y0, np.asarray(s.y[i])], POSITION_SCALE),
        heading=delta_coded(np.r_[h0, np.asarray(s.theta[i])], HEADING_SCALE))
    # One small integer per step: bit 0 g_a, bit 1 g_b, bits 2-3 the holder + 1 (0 nobody yet), bit 4 a switch.
    flags = (np.asarray(trace.turn_a[i], np.int64) | np.asarray(trace.turn_b[i], np.int64) << 1
             | (holder[i].astype(np.int64) + 1) << 2 | switched[i].astype(np.int64) << 4)
    error = lambda e: np.round(np.asarray(e[i], np.float64) * ERROR_SCALE).astype(np.int64).tolist()
    return dict(a=track(trace.a, *g.start_a, g.heading_a), b=track(trace.b, *g.start_b, g.heading_b),
                flags=flags.tolist(), error_a=error(trace.prediction_error_a), error_b=error(trace.prediction_error_b))


def games(run, generations, steps: int, noise_seed: int) -> dict:
    trace, holder, switched = play(run, generations, steps, noise_seed)
    G = len(generations)
    return dict(generations=list(generations), steps=steps, noise=run.config.game.sensor_noise, noise_seed=noise_seed,
                noise_free=[encode_game(trace, holder, switched, i, run.config) for i in range(G)],
                noisy=[encode_game(trace, holder, switched, G + i, run.config) for i in range(G)])


def labels(panels) -> dict:
    """Classify's label of each classified generation, for the player's generation menu."""
    return {str(g): l for p in panels if p["kind"] == "labels" for g, l in zip(p["x"], p["labels"])}


def collect(run, generations, steps: int, noise_seed: int, analysis_folder: Path, trials=None) -> dict:
    """Everything the page shows, by the run's task: a turn-taking run's games of `steps` steps (noisy ones with
    `noise_seed`); a perceptual crossing run's best pairs' `trials` (trial numbers; None: trace.trial_indices'
    default), which play as long as its config says."""
    panels, notes = analyses(analysis_folder)
    about = dict(path=str(run.path), seed=run.seed, generations=len(run.generations), analysis=str(analysis_folder))
    if tasks.of(run.config) is tasks.PERCEPTUAL_CROSSING:
        chosen = trace.trial_indices(None, run.config.pce) if trials is None else list(trials)
        return dict(task=run.config.task, run=about,
                    scales=dict(position=ring.POSITION_SCALE), game=ring.settings(run.config),
                    history=history(run, ring.HISTORY_PLOTS), panels=panels, notes=notes,
                    games=ring.games(run, generations, chosen))
    g, v = run.config.game, run.config.vehicle
    return dict(
        run=about,
        scales=dict(position=POSITION_SCALE, heading=HEADING_SCALE, error=ERROR_SCALE),
        game=dict(rear_scope_r=g.rear_scope_r, rear_scope_phi=g.rear_scope_phi, min_turn_hold=g.min_turn_hold,
                  sensor_noise=g.sensor_noise, radius=v.radius, require_facing=g.require_facing),
        history=history(run), panels=panels, notes=notes, labels=labels(panels),
        games=games(run, generations, steps, noise_seed))
