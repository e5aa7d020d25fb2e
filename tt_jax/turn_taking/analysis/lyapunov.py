"""Beyond the paper: a quantitative regular/chaotic classifier for the paper's visual split (section 4.1).

The largest Lyapunov exponent lambda of the coupled two-agent system (both vehicles, both networks' context
units) along the noise-free game, from the tangent dynamics: a tangent vector u is pushed through each step
with forward-mode derivatives (jax.jvp, exact Jacobian-vector products, no finite differences) and renormalised
every step; lambda is the mean of log |u'| per neural step (Benettin et al. 1980). lambda > 0: nearby games
separate exponentially (chaotic); lambda ~ 0 for a periodic or quasi-periodic orbit (regular); lambda < 0 for a
stable fixed point. Beside it, trail statistics: the coefficient of variation of the intervals between role
switches (~0 for periodic exchanges) and the area the pair covers.

Conditional exponents, lambda_{A|B} and lambda_{B|A}. lambda_{A|B} is the largest exponent of A's own state
s_A = (A's vehicle, its inputs y_A(t), its context units c_A(t - 1)) under A's step with B's recorded trail as a
fixed, time-dependent input:
    s_A(t + 1) = F_A(s_A(t), b(t + 1)),    lambda_{A|B} = lim (1/T) sum_t log |dF_A/ds_A(t) u(t)|,  |u(t)| = 1,
where b(t + 1) is B's vehicle after step t in the noise-free coupled game (`tt_jax.turn_taking.analysis.virtual`'s
recorded partner). Along that recording A's orbit is its orbit in the coupled game, so lambda_{A|B} differs from the
coupled lambda only in the tangent dynamics: a perturbation of A no longer reaches B and comes back (B's
response is cut), so it measures how A alone amplifies or damps a perturbation of itself while following B.
The coupled lambda is never below 0 (moving both agents together changes nothing: a neutral direction); the
recording fixes the frame, so lambda_{A|B} < 0 for a follower that damps its own perturbations. lambda_{B|A}
likewise. The finite-time exponent over the steps [t0, t1) of the game is the mean of the per-step
log growths over those steps, with the tangent vector carried (and renormalised) from step 0:
    lambda_{A|B}(t0, t1) = 1/(t1 - t0) sum_{t0 <= t < t1} log |dF_A/ds_A(t) u(t)|.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.study.common import figure
from tt_jax.turn_taking.analysis import targets
from tt_jax.turn_taking.analysis.trails import trails
from tt_jax.turn_taking.analysis.virtual import recorded_partner_step
from tt_jax.turn_taking.model import game, network, vehicle


def largest_lyapunov(step, state, steps: int, key, transient: int = 0, xs=None):
    """lambda of the map state -> step(state) (any pytree of float arrays), per step, along the orbit from
    `state` after `transient` steps; also returns the per-step log growths [steps].

    With `xs` (a pytree of arrays with leading axis transient + steps) the map is time-dependent,
    state -> step(state, x_t): x_t is a fixed input at step t, so no tangent flows through it."""
    leaves, treedef = jax.tree.flatten(state)
    keys = jax.random.split(key, len(leaves))
    u = jax.tree.unflatten(
        treedef, [jax.random.normal(k, jnp.shape(x), jnp.result_type(x)) for k, x in zip(keys, leaves)]
    )

    def norm(t):
        return jnp.sqrt(sum(jnp.sum(x ** 2) for x in jax.tree.leaves(t)))

    def body(carry, x_t):
        s, t = carry
        s, t = jax.jvp(step if xs is None else (lambda s: step(s, x_t)), (s,), (t,))
        n = norm(t)
        return (s, jax.tree.map(lambda x: x / n, t)), jnp.log(n)

    def scan(carry, first, length):
        inputs = None if xs is None else jax.tree.map(lambda x: x[first:first + length], xs)
        return jax.lax.scan(body, carry, inputs, length=length)

    u = jax.tree.map(lambda x: x / norm(u), u)
    carry = (state, u)
    if transient:
        carry, _ = scan(carry, 0, transient)
    _, logs = scan(carry, transient, steps)
    return jnp.mean(logs), logs


def finite_time(logs, start: int, end: int):
    """The finite-time exponent over the steps [start, end) from per-step log growths counted from step 0."""
    return jnp.mean(jnp.asarray(logs)[..., start:end], axis=-1)


class OwnState(NamedTuple):
    """What carries one agent from step to step when its partner is a recording: s_A of lambda_{A|B}."""

    vehicle: vehicle.VehicleState
    inputs: jax.Array  # y(t) [3]
    context: jax.Array  # c(t - 1) [L]


def own_state(s: game.GameState, i: int) -> OwnState:
    """Agent i's (0: A, 1: B) part of a game state."""
    return OwnState(game.agent(s.agents, i), s.inputs[:, i], s.context[:, i])


def conditional_step(weights, i: int, config):
    """F_A (i = 0) or F_B (i = 1): (own state, partner's recorded vehicle after the step) -> next own state.
    `weights` are the live agent's own (network.unflatten of its genome)."""
    def step(own: OwnState, partner: vehicle.VehicleState) -> OwnState:
        agents, view, out = recorded_partner_step(weights, own.vehicle, own.inputs, own.context, partner, config, i)
        return OwnState(game.agent(agents, i), view.inputs[:, i], out.context)
    return step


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


def pair_exponents(genomes_a, genomes_b, config, steps: int, transient: int, window=None, seed: int = 0) -> dict:
    """The coupled lambda, lambda_{A|B} and lambda_{B|A} of each noise-free game of the pairs [G, D], [G] each:
    over `steps` steps after `transient` (keys lyapunov, lambda_a_given_b, lambda_b_given_a), and with `window`
    = (t0, t1), steps of the game with t1 <= transient + steps, finite-time over [t0, t1) (the same keys + _ft;
    None without a window). One vmapped call for all pairs; the coupled lambda uses game_lyapunov's tangent."""
    total = transient + steps
    if window is not None and not 0 <= window[0] < window[1] <= total:
        raise ValueError(f"window {window} is not inside the {total} steps of the game")
    keys = jax.random.split(jax.random.PRNGKey(seed), len(genomes_a))
    logs = _log_growths(jnp.asarray(genomes_a), jnp.asarray(genomes_b), keys, config, total)
    out = {}
    for name, log in zip(("lyapunov", "lambda_a_given_b", "lambda_b_given_a"), logs):
        out[name] = np.asarray(jnp.mean(log[:, transient:], axis=-1))
        out[f"{name}_ft"] = None if window is None else np.asarray(finite_time(log, *window))
    return out


@functools.partial(jax.jit, static_argnames=("config", "steps"))
def _log_growths(genomes_a, genomes_b, keys, config, steps: int):
    """Per-step log growths from step 0 of the coupled, A|B and B|A tangent dynamics: 3 x [G, steps]."""
    zero = jnp.zeros((2, network.N_INPUT))

    def one(a, b, key):
        weights = game.pair_weights(a, b, config)
        start = game.initial_game_state(config)
        coupled = largest_lyapunov(lambda s: game.step(weights, s, zero, config)[0], start, steps, key)[1]
        # the recordings: each vehicle after every step of the same noise-free game
        trace = game.run(a, b, start, jnp.zeros((steps, 2, network.N_INPUT)), config, record=True)[1]
        key_a, key_b = jax.random.split(jax.random.fold_in(key, 1))
        own = [network.unflatten(g, config.network) for g in (a, b)]
        a_given_b = largest_lyapunov(conditional_step(own[0], 0, config), own_state(start, 0), steps, key_a,
                                     xs=trace.b)[1]
        b_given_a = largest_lyapunov(conditional_step(own[1], 1, config), own_state(start, 1), steps, key_b,
                                     xs=trace.a)[1]
        return coupled, a_given_b, b_given_a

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
    # the conditional exponents beside the coupled one: where they sit below it, the chaos is in the coupling
    for key, colour, name in (("lambda_a_given_b", "tab:orange", "A|B"), ("lambda_b_given_a", "tab:purple", "B|A")):
        if all(key in r for r in rows):
            axes[0].plot(g, [r[key] for r in rows], "-", color=colour, lw=0.8, label=f"lambda {name}")
    axes[0].axhline(lambda_threshold, color="k", ls=":", lw=0.8)
    axes[0].legend(fontsize=7)
    axes[2].set_xlabel("generation")
    return fig


def classify_pairs(genomes_a, genomes_b, config, steps: int, transient: int, min_switches: float,
                   lambda_threshold: float, seed: int = 0, window=None) -> list[dict]:
    """Label each pair [G, D] regular / chaotic / no turn-taking, with the numbers behind the label; beside the
    coupled exponent, lambda_{A|B} and lambda_{B|A} (whole orbit after the transient and, over the game's steps
    `window` = (t0, t1), finite-time; the _ft values are None without a window)."""
    exponents = pair_exponents(genomes_a, genomes_b, config, steps, transient, window, seed)
    lam = exponents["lyapunov"]
    t = trails(genomes_a, genomes_b, config, steps, 0.0)["noise_free"]
    rows = []
    for i in range(len(genomes_a)):
        switches = float(t["switches"][i])
        extra = {k: (None if v is None else float(v[i])) for k, v in exponents.items() if k != "lyapunov"}
        rows.append(dict(lyapunov=float(lam[i]), **extra, switches=switches,
                         interval_cv=interval_cv(t["switch_steps"][i]),
                         area=covered_area(np.stack([t["a"][i], t["b"][i]]), config.game.rear_scope_r),
                         turn_performance=float(t["turn_performance"][i]), turn_share_a=float(t["turn_share_a"][i]),
                         label=label(switches, float(lam[i]), min_switches, lambda_threshold,
                                     float(t["turn_share_a"][i]))))
    return rows
