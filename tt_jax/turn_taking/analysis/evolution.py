"""The paper's first figures from any run folder: best fitness of each population per generation, and a grid
of the best pair's noise-free trails at chosen generations (the paper's a: regular ... h: chaotic)."""

from __future__ import annotations

import string

import numpy as np

from tt_jax.study.common import figure


def plot_fitness(history: dict):
    fig, axes = figure(2, 1, figsize=(9, 5.5), sharex=True)
    g = history["generation"] if "generation" in history else np.arange(len(history["best_fitness_a"]))
    axes[0].plot(g, history["best_fitness_a"], lw=0.6, color="tab:red", label="best of A")
    axes[0].plot(g, history["best_fitness_b"], lw=0.6, color="tab:blue", label="best of B")
    axes[0].set_ylabel("fitness F (eq. 7)")
    axes[0].legend(fontsize=7)
    axes[1].plot(g, history["pair_turn_performance"], lw=0.6, color="k", label="best pair (noisy, as evolved)")
    axes[1].set_ylabel("turn performance")
    axes[1].set_xlabel("generation")
    axes[1].legend(fontsize=7)
    return fig


def plot_trail_grid(result: dict, generations, columns: int = 4):
    """Noise-free trails (from trails.trails) in a grid labelled a, b, c, ..."""
    G = len(generations)
    rows = -(-G // columns)
    fig, axes = figure(rows, min(columns, G), figsize=(3.2 * min(columns, G), 3.2 * rows), squeeze=False)
    r = result["noise_free"]
    for i, ax in enumerate(axes.ravel()):
        if i >= G:
            ax.axis("off")
            continue
        ax.plot(*r["a"][i].T, color="tab:red", lw=0.6)
        ax.plot(*r["b"][i].T, color="tab:blue", lw=0.6)
        sw = r["switch_steps"][i]
        ax.plot(*r["a"][i][sw + 1].T, "o", ms=2.5, mfc="none", color="k")
        ax.plot(*r["a"][i][0], "k*", ms=6)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=6)
        letter = string.ascii_lowercase[i % 26]
        ax.set_title(f"{letter}: gen {generations[i]}, tp {r['turn_performance'][i]:.2f}, {len(sw)} switches",
                     fontsize=7)
    fig.suptitle("best pair, noise-free, from the start (A red, B blue; o: turn exchanges; *: A's start)", fontsize=8)
    return fig
