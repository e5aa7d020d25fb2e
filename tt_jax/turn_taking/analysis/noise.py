"""Paper section 4.1, turn performance against noise strength, and noise-induced turn-taking: pairs that take
turns only above a critical noise level and, without noise, fall into a one-sided attractor (one agent chasing
the other round a circle, so that only one ever has the turn)."""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.study.common import figure
from tt_jax.turn_taking.analysis import targets
from tt_jax.turn_taking.batch import replay


def noise_sweep(genomes_a, genomes_b, config, levels, repeats: int, steps: int, seed: int = 0) -> dict:
    """Each pair [G, D] at every noise amplitude of `levels` with `repeats` noise seeds: one batch of
    G x len(levels) x repeats games. Statistics are [G, levels, repeats]."""
    G, L = len(genomes_a), len(levels)
    n = G * L * repeats
    index = np.arange(n)
    pair, level = index // (L * repeats), (index // repeats) % L
    keys = jax.random.split(jax.random.PRNGKey(seed), L * repeats)[index % (L * repeats)]
    amps = jnp.asarray(np.asarray(levels, np.float32)[level])
    trace = replay.play_pairs(np.asarray(genomes_a)[pair], np.asarray(genomes_b)[pair], keys, amps, config, steps,
                              record=False)
    stats = replay.pair_statistics(trace, config)
    return {k: v.reshape(G, L, repeats) for k, v in stats._asdict().items()}


def noise_induced(sweep: dict, levels, tp_threshold: float, min_switches: float) -> list[dict]:
    """Per pair: does it take turns without noise, and if not, the smallest noise level at which it does
    (mean turn performance >= tp_threshold, mean switches >= min_switches and neither agent above 70 % of
    the turn time, over the noise seeds)."""
    tp, sw, share = (np.mean(sweep[k], axis=-1) for k in ("turn_performance", "switches", "turn_share_a"))
    out = []
    for i in range(tp.shape[0]):
        balanced = targets.balanced(share[i])
        taking = (tp[i] >= tp_threshold) & targets.takes_turns(sw[i], share[i], min_switches)
        one_sided = bool(not balanced[0] or tp[i, 0] == 0)
        induced = (not taking[0]) and bool(taking[1:].any())
        critical = float(levels[1 + int(np.argmax(taking[1:]))]) if induced else None
        out.append(dict(noise_free_turn_taking=bool(taking[0]), noise_free_one_sided=one_sided,
                        noise_induced=induced, critical_noise=critical))
    return out


def plot(sweep: dict, levels, generations, verdicts, evolution_noise: float):
    fig, axes = figure(1, 2, figsize=(10, 4))
    for name, ax in zip(("turn_performance", "switches"), axes):
        for i, g in enumerate(generations):
            mean, sd = sweep[name][i].mean(-1), sweep[name][i].std(-1)
            (line,) = ax.plot(
                levels,
                mean,
                "o-",
                ms=3,
                label=f"gen {g}" + (" (noise-induced)" if verdicts[i]["noise_induced"] else ""),
            )
            ax.fill_between(levels, mean - sd, mean + sd, color=line.get_color(), alpha=0.15)
            if verdicts[i]["critical_noise"] is not None:
                ax.axvline(verdicts[i]["critical_noise"], color=line.get_color(), ls="--", lw=0.8)
        ax.axvline(evolution_noise, color="grey", ls=":", lw=0.8)
        ax.set_xlabel("sensor noise amplitude")
        ax.set_ylabel(name.replace("_", " "))
    axes[0].legend(fontsize=7)
    fig.suptitle("best pair against noise strength (mean +- sd over noise seeds; dotted: evolution's noise; "
                 "dashed: critical noise)", fontsize=9)
    return fig
