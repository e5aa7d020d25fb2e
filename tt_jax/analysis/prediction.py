"""Paper section 4.2, prediction and role switching: each agent's prediction error step by step with the turn
segments under it, and a measured answer to the claim that prediction error rises sharply when the turn
switches: the mean error within `window` steps of a switch against the mean elsewhere, with a permutation
test (the same number of switch times placed at random)."""

from __future__ import annotations

import jax
import numpy as np

from tt_jax.analysis.common import figure
from tt_jax.batch import replay
from tt_jax.model import fitness


def prediction_at_switches(genomes_a, genomes_b, config, steps: int, window: int, permutations: int,
                           seed: int = 0) -> dict:
    """Noise-free games of the pairs [G, D]; per pair the error near switches vs elsewhere."""
    G = len(genomes_a)
    keys = jax.random.split(jax.random.PRNGKey(seed), G)
    trace = replay.play_pairs(genomes_a, genomes_b, keys, np.zeros(G, np.float32), config, steps, record=False)
    holder, switched, _ = jax.vmap(lambda a, b: fitness.turn_holder(a, b, config.game.min_turn_hold))(
        trace.turn_a, trace.turn_b)
    error = np.asarray(trace.prediction_error_a) + np.asarray(trace.prediction_error_b)
    rng = np.random.default_rng(seed)
    rows = [switch_window_ratio(error[i], np.flatnonzero(np.asarray(switched[i])), window, permutations, rng)
            for i in range(G)]
    return dict(per_pair=rows, error_a=np.asarray(trace.prediction_error_a), error_b=np.asarray(trace.prediction_error_b),
                holder=np.asarray(holder), turn_a=np.asarray(trace.turn_a), turn_b=np.asarray(trace.turn_b),
                switch_steps=[np.flatnonzero(np.asarray(s)) for s in switched])


def switch_window_ratio(error, at, window: int, permutations: int, rng) -> dict:
    """Mean of error [steps] within `window` steps of the switch steps `at`, over its mean elsewhere, and the
    one-sided permutation p-value of that ratio (switch times drawn at random, as many as there are)."""
    steps = len(error)
    row = dict(switches=int(len(at)), near=None, elsewhere=None, ratio=None, p_value=None)
    mask = _near(at, steps, window)
    if not len(at) or mask.all():
        return row
    near, far = error[mask].mean(), error[~mask].mean()
    ratio = near / far if far > 0 else np.inf
    null = np.empty(permutations)
    for k in range(permutations):
        m = _near(rng.choice(steps, size=len(at), replace=False), steps, window)
        null[k] = error[m].mean() / max(error[~m].mean(), 1e-30) if not m.all() else 1.0
    row.update(near=near, elsewhere=far, ratio=ratio, p_value=(1 + np.sum(null >= ratio)) / (1 + permutations))
    return row


def _near(at, steps: int, window: int) -> np.ndarray:
    mask = np.zeros(steps, bool)
    for s in at:
        mask[max(0, s - window): s + window + 1] = True
    return mask


def plot(result: dict, generations, window: int):
    G = len(generations)
    fig, axes = figure(G, 1, figsize=(11, 2.6 * G), squeeze=False)
    for i, (g, ax) in enumerate(zip(generations, axes[:, 0])):
        t = np.arange(result["error_a"].shape[1])
        top = max(result["error_a"][i].max(), result["error_b"][i].max(), 1e-6) * 1.05
        ax.fill_between(t, 0, top, where=result["turn_a"][i], color="tab:red", alpha=0.15, step="mid", lw=0,
                        label="A's turn")
        ax.fill_between(t, 0, top, where=result["turn_b"][i], color="tab:blue", alpha=0.15, step="mid", lw=0,
                        label="B's turn")
        ax.plot(t, result["error_a"][i], color="tab:red", lw=0.7, label="P_a(t)")
        ax.plot(t, result["error_b"][i], color="tab:blue", lw=0.7, label="P_b(t)")
        for s in result["switch_steps"][i]:
            ax.axvline(s, color="k", lw=0.5, ls="--")
        r = result["per_pair"][i]
        verdict = (f"error within {window} steps of a switch / elsewhere = {r['ratio']:.2f} (p = {r['p_value']:.3f})"
                   if r["ratio"] is not None else "no switch to compare")
        ax.set_title(f"gen {g}: {r['switches']} switches; {verdict}", fontsize=8)
        ax.set_ylim(0, top)
        ax.set_ylabel("prediction error")
    axes[0, 0].legend(fontsize=7, ncol=4, loc="upper right")
    axes[-1, 0].set_xlabel("step")
    return fig
