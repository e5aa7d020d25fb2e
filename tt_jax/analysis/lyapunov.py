"""Beyond the paper: a quantitative regular/chaotic classifier for the paper's visual split (section 4.1).

The largest Lyapunov exponent lambda of the coupled two-agent system (both vehicles, both networks' context
units) along the noise-free game, from the tangent dynamics: a tangent vector u is pushed through each step
with forward-mode derivatives (jax.jvp, exact Jacobian-vector products, no finite differences) and renormalised
every step; lambda is the mean of log |u'| per neural step (Benettin et al. 1980). lambda > 0: nearby games
separate exponentially (chaotic); lambda ~ 0 for a periodic or quasi-periodic orbit (regular); lambda < 0 for a
stable fixed point. Beside it, trail statistics: the coefficient of variation of the intervals between role
switches (~0 for periodic exchanges) and the area the pair covers.
"""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.analysis import targets
from tt_jax.analysis.common import figure
from tt_jax.analysis.trails import trails
from tt_jax.model import game, network


def largest_lyapunov(step, state, steps: int, key, transient: int = 0):
    """lambda of the map state -> step(state) (any pytree of float arrays), per step, along the orbit from
    `state` after `transient` steps; also returns the per-step log growths [steps]."""
    leaves, treedef = jax.tree.flatten(state)
    keys = jax.random.split(key, len(leaves))
    u = jax.tree.unflatten(treedef, [jax.random.normal(k, jnp.shape(x), jnp.result_type(x)) for k, x in zip(keys, leaves)])

    def norm(t):
        return jnp.sqrt(sum(jnp.sum(x ** 2) for x in jax.tree.leaves(t)))

    def body(carry, _):
        s, t = carry
        s, t = jax.jvp(step, (s,), (t,))
        n = norm(t)
        return (s, jax.tree.map(lambda x: x / n, t)), jnp.log(n)

    u = jax.tree.map(lambda x: x / norm(u), u)
    carry = (state, u)
    if transient:
        carry, _ = jax.lax.scan(body, carry, None, length=transient)
    _, logs = jax.lax.scan(body, carry, None, length=steps)
    return jnp.mean(logs), logs


def game_lyapunov(genomes_a, genomes_b, config, steps: int, transient: int, seed: int = 0):
    """lambda per neural step of each noise-free game of the pairs [G, D]: [G]."""
    keys = jax.random.split(jax.random.PRNGKey(seed), len(genomes_a))
    return np.asarray(_game_lyapunov(jnp.asarray(genomes_a), jnp.asarray(genomes_b), keys, config, steps, transient))


@functools.partial(jax.jit, static_argnames=("config", "steps", "transient"))
def _game_lyapunov(genomes_a, genomes_b, keys, config, steps: int, transient: int):
    zero = jnp.zeros((2, network.N_INPUT))

    def one(a, b, key):
        weights = game.pair_weights(a, b, config)
        return largest_lyapunov(lambda s: game.step(weights, s, zero, config)[0], game.initial_game_state(config),
                                steps, key, transient)[0]

    return jax.vmap(one)(genomes_a, genomes_b, keys)


def interval_cv(switch_steps) -> float:
    """Coefficient of variation of the intervals between role switches (nan with fewer than 3 switches)."""
    gaps = np.diff(np.asarray(switch_steps))
    return float(np.std(gaps) / np.mean(gaps)) if len(gaps) >= 2 else float("nan")


def covered_area(positions, cell: float) -> float:
    """Area of the grid cells (side `cell`) that either agent's trail visits; positions [..., 2]."""
    cells = np.unique(np.floor(np.asarray(positions).reshape(-1, 2) / cell).astype(np.int64), axis=0)
    return float(len(cells) * cell ** 2)


def label(switches: float, lam: float, min_switches: float, lambda_threshold: float, share_a: float = 0.5) -> str:
    """No turn-taking: fewer than min_switches role switches, or one agent above 70 % of the turn time."""
    if not targets.takes_turns(switches, share_a, min_switches):
        return "no turn-taking"
    return "chaotic" if lam > lambda_threshold else "regular"


def plot(generations, rows, lambda_threshold: float):
    fig, axes = figure(3, 1, figsize=(9, 7), sharex=True)
    g = np.asarray(generations)
    colours = {"regular": "tab:green", "chaotic": "tab:red", "no turn-taking": "tab:grey"}
    for key, ax, name in (("lyapunov", axes[0], "largest Lyapunov exponent / step"),
                          ("interval_cv", axes[1], "CV of switch intervals"),
                          ("area", axes[2], "area covered")):
        ax.plot(g, [r[key] for r in rows], "-", color="k", lw=0.5)
        for kind, colour in colours.items():
            sel = [i for i, r in enumerate(rows) if r["label"] == kind]
            ax.plot(g[sel], [rows[i][key] for i in sel], "o", ms=3.5, color=colour, label=kind)
        ax.set_ylabel(name, fontsize=8)
    axes[0].axhline(lambda_threshold, color="k", ls=":", lw=0.8)
    axes[0].legend(fontsize=7)
    axes[2].set_xlabel("generation")
    return fig


def classify_pairs(genomes_a, genomes_b, config, steps: int, transient: int, min_switches: float,
                   lambda_threshold: float, seed: int = 0) -> list[dict]:
    """Label each pair [G, D] regular / chaotic / no turn-taking, with the numbers behind the label."""
    lam = game_lyapunov(genomes_a, genomes_b, config, steps, transient, seed)
    t = trails(genomes_a, genomes_b, config, steps, 0.0)["noise_free"]
    rows = []
    for i in range(len(genomes_a)):
        switches = float(t["switches"][i])
        rows.append(dict(lyapunov=float(lam[i]), switches=switches, interval_cv=interval_cv(t["switch_steps"][i]),
                         area=covered_area(np.stack([t["a"][i], t["b"][i]]), config.game.rear_scope_r),
                         turn_performance=float(t["turn_performance"][i]), turn_share_a=float(t["turn_share_a"][i]),
                         label=label(switches, float(lam[i]), min_switches, lambda_threshold,
                                     float(t["turn_share_a"][i]))))
    return rows
