"""Paper section 4.4, coupling across generations: the best agent of A from one generation against the best
of B from another. The whole matrix (A-generation x B-generation) of turn performance is one batch of games;
its rows and columns are the paper's curves (e.g. A of generation 10,000 against every B)."""

from __future__ import annotations

import jax
import numpy as np

from tt_jax.study.common import figure
from tt_jax.turn_taking.batch import replay


def coupling_matrix(best_a, best_b, config, steps: int, noise_amplitude: float, repeats: int, seed: int = 0,
                    batch: int = 4096, progress=None) -> dict:
    """Turn performance and switches of best_a[i] against best_b[j] for all i, j: [GA, GB] (mean over
    `repeats` noise seeds). Games go in batches of at most `batch` (one compiled shape, the last padded), each
    batch a step of `progress` (iterable, total, desc), e.g. a tqdm."""
    GA, GB = len(best_a), len(best_b)
    n = GA * GB * repeats
    index = np.arange(n)
    ia, ib = index // (GB * repeats), (index // repeats) % GB
    keys = np.asarray(jax.random.split(jax.random.PRNGKey(seed), repeats))[index % repeats]
    stats = replay.statistics(best_a[ia], best_b[ib], keys, noise_amplitude, config, steps, min(batch, n), progress)
    tp, sw, share = stats.turn_performance, stats.switches, stats.turn_share_a
    shape = (GA, GB, repeats)
    return dict(turn_performance=tp.reshape(shape).mean(-1), switches=sw.reshape(shape).mean(-1),
                turn_share_a=share.reshape(shape).mean(-1), games=n)


def plot(result: dict, generations_a, generations_b, focus_a: int, focus_b: int):
    fig, axes = figure(1, 2, figsize=(11, 4.4))
    tp = result["turn_performance"]
    ga, gb = np.asarray(generations_a), np.asarray(generations_b)
    im = axes[0].imshow(
        tp,
        origin="lower",
        aspect="auto",
        cmap="viridis",
        vmin=0,
        vmax=max(tp.max(), 1e-3),
        extent=(gb[0] - 0.5, gb[-1] + 0.5, ga[0] - 0.5, ga[-1] + 0.5) if len(ga) > 1 and len(gb) > 1 else None,
    )
    fig.colorbar(im, ax=axes[0], label="turn performance")
    axes[0].set_xlabel("generation of B")
    axes[0].set_ylabel("generation of A")
    axes[0].set_title("best A of one generation against best B of another", fontsize=8)
    i, j = list(ga).index(focus_a), list(gb).index(focus_b)
    axes[1].plot(gb, tp[i], "o-", ms=3, color="tab:red", label=f"A of gen {focus_a} vs B of every gen")
    axes[1].plot(ga, tp[:, j], "s-", ms=3, color="tab:blue", label=f"B of gen {focus_b} vs A of every gen")
    axes[1].set_xlabel("generation of the partner")
    axes[1].set_ylabel("turn performance")
    axes[1].legend(fontsize=7)
    return fig
