"""Paper section 4.1, noise and trails: the best pair's trail with and without sensor noise from the same start,
overlaid, with the points where the turn changes hands marked."""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.study.common import figure
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.model import fitness


def switch_steps(turn_a, turn_b, min_hold: int) -> np.ndarray:
    """Steps at which the turn changed hands (held for min_hold steps), of one game."""
    return np.flatnonzero(_switched(jnp.asarray(turn_a)[None], jnp.asarray(turn_b)[None], min_hold)[0])


@functools.partial(jax.jit, static_argnames="min_hold")
def _switched(turn_a, turn_b, min_hold: int):
    """fitness.turn_holder's switch flags of games [G, steps], in one compiled call: game by game, its scan ran
    op by op and compiled again for every game (nine tenths of the time of a batch of trails)."""
    return jax.vmap(lambda a, b: fitness.turn_holder(a, b, min_hold)[1])(turn_a, turn_b)


def centre_shift(noise_free: dict, noisy: dict, i: int) -> float:
    """How far pair i's trail moves its centre (the mean of both agents' positions) when noise is added: "the
    same place" of section 4.1. Written out as sqrt(dx*dx + dy*dy), each operation rounded as IEEE 754 says, so
    every machine gives the same last bit: np.linalg.norm goes through the machine's BLAS, whose kernel (with
    or without fused multiply-add) depends on the CPU."""
    centre = lambda r: np.concatenate([r["a"][i], r["b"][i]]).mean(axis=0)
    dx, dy = centre(noise_free) - centre(noisy)
    return float(np.sqrt(dx * dx + dy * dy))


def trails(genomes_a, genomes_b, config, steps: int, noise_amplitude: float, noise_seed: int = 0) -> dict:
    """Every pair (rows of genomes_a, genomes_b [G, D]) played noise-free and with noise of the given amplitude;
    one batch of 2G games. Positions are [G, steps + 1] with the start first."""
    G = len(genomes_a)
    keys = jax.random.split(jax.random.PRNGKey(noise_seed), G)
    keys = jnp.concatenate([keys, keys])
    amps = jnp.concatenate([jnp.zeros(G), jnp.full(G, noise_amplitude)]).astype(jnp.float32)
    a, b = np.concatenate([genomes_a, genomes_a]), np.concatenate([genomes_b, genomes_b])
    trace = replay.play_pairs(a, b, keys, amps, config, steps)
    stats = replay.pair_statistics(trace, config)
    start = config.game
    pos = lambda s, x0, y0: np.concatenate(
        [np.broadcast_to([[x0, y0]], (2 * G, 1, 2)), np.stack([np.asarray(s.x), np.asarray(s.y)], -1)], axis=1)
    xa, xb = pos(trace.a, *start.start_a), pos(trace.b, *start.start_b)
    heading = lambda s, h0: np.concatenate([np.full((2 * G, 1), h0), np.asarray(s.theta)], axis=1)
    ha, hb = heading(trace.a, start.heading_a), heading(trace.b, start.heading_b)
    switched = np.asarray(_switched(trace.turn_a, trace.turn_b, config.game.min_turn_hold))
    out = {}
    for name, rows in (("noise_free", slice(0, G)), ("noisy", slice(G, 2 * G))):
        ta, tb = np.asarray(trace.turn_a[rows]), np.asarray(trace.turn_b[rows])
        out[name] = dict(
            a=xa[rows], b=xb[rows], theta_a=ha[rows], theta_b=hb[rows], turn_a=ta, turn_b=tb,
            **{k: v[rows] for k, v in stats._asdict().items()},
            switch_steps=[np.flatnonzero(s) for s in switched[rows]],
        )
    return out


def plot(result: dict, generations, title: str = "best pair trails"):
    G = len(generations)
    fig, axes = figure(1, G, figsize=(4.2 * G, 4.2), squeeze=False)
    for i, (g, ax) in enumerate(zip(generations, axes[0])):
        for name, style, alpha in (("noise_free", "-", 1.0), ("noisy", ":", 0.7)):
            r = result[name]
            ax.plot(*r["a"][i].T, style, color="tab:red", lw=0.8, alpha=alpha, label=f"A {name.replace('_', '-')}")
            ax.plot(*r["b"][i].T, style, color="tab:blue", lw=0.8, alpha=alpha, label=f"B {name.replace('_', '-')}")
        sw = result["noise_free"]["switch_steps"][i]
        for who, colour in (("a", "tab:red"), ("b", "tab:blue")):
            pts = result["noise_free"][who][i][sw + 1]  # position after the switching step
            ax.plot(*pts.T, "o", ms=3.5, mfc="none", color="k")
        ax.plot(*result["noise_free"]["a"][i][0], "k*", ms=8)
        ax.set_title(f"gen {g}: tp {result['noise_free']['turn_performance'][i]:.2f} / "
                     f"{result['noisy']['turn_performance'][i]:.2f} (noisy), {len(sw)} switches", fontsize=8)
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
    axes[0][0].legend(fontsize=6, loc="best")
    fig.suptitle(f"{title} (solid: noise-free, dotted: with noise; o: turn exchanges; *: start)", fontsize=9)
    return fig
