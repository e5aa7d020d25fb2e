"""Paper section 4.1, three attractors: does one pair, without noise, settle from different starts on "A chases the
rear of B closely", on "the opposite" and on "both agents chase each other", each a circular (closed) orbit, and
does noise carry it from one to another? The measure registered in docs/preregistration-addendum.md; every
number it uses comes from the addendum's JSON (`docs/results/confirmatory/addendum.json`, key "measure").

A settled stretch of a game (a window of steps) is put in one class (`classify`):

- *turn-taking*: at least `turn_taking_switches` role switches per 1,000 steps (`fitness.turn_holder`; the
  plan's label asks 6 in a game of 1,000 steps);
- *A chases B*: A has the turn in at least `chase_turn_time` of the window's steps, holds at least
  `chase_share` of all turn time, and the turn switched at most `chase_max_switches` times;
- *B chases A*: the same with the roles exchanged;
- *mutual chase*: the turn is held (by either agent) in at most `mutual_turn_time` of the steps, and both agents
  circle round one centre: each goes `circle_revolutions` net revolutions or more round the window's mean
  midpoint of the pair (two agents spinning on the spot far apart do not);
- *other*: anything else (roaming apart, a chase that keeps slipping out of the rear scope, a few exchanges).

The noise-free games (`noise_free_games`) start from a grid of placements: A where the config puts it, B
`distance` to its right, each facing one of `headings` (all combinations), with the evolution's start among them.
A game is *settled* when the two halves of its window after `transient` and the whole window have one class; it
*changes attractor* when its halves are two different chase classes. The pair's attractors are the chase classes
(A chases, B chases, mutual) on which settled games lie and that are closed orbits
(`periodicity.closed_orbits`, up to `orbit_games` of the class's settled games, in grid order: the class counts
when one of them is closed).

The noisy games (`noisy_games`): `noisy_repeats` games of `noisy_steps` steps from the evolution's start with the
evolution's sensor noise, each cut into windows of `noisy_window` steps and each window classified. The pair
shows *noise-driven transitions* when, in one game, two successive windows among those in a chase class are in
different chase classes (windows of another class in between are skipped).

A pair has *three attractors* when its attractors are all three chase classes and no noise-free game changes
attractor; the row `three_attractors` occurs on a seed with at least one base pair that has three attractors and
noise-driven transitions.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.run.select import best_pairs
from tt_jax.turn_taking.analysis import periodicity
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import fitness, game, network, noise, sensors, vehicle

A_CHASES, B_CHASES, MUTUAL, TURN_TAKING, OTHER = "a_chases", "b_chases", "mutual_chase", "turn_taking", "other"
CLASSES = (A_CHASES, B_CHASES, MUTUAL, TURN_TAKING, OTHER)
CHASES = (A_CHASES, B_CHASES, MUTUAL)  # the paper's three attractors
CODES = dict(zip(CLASSES, "ABMTO"))  # one letter per class, for the per-start lists of the JSON
BATCH = 640  # noise-free games per compiled call (ten pairs' starts); a game's result does not depend on it
NOISY_BATCH = 400  # noisy games per compiled call


# --- games from any start ----------------------------------------------------------------------------------------

def start_grid(config: Config, headings, distances) -> np.ndarray:
    """The start placements [6, K] (x_a, y_a, heading_a, x_b, y_b, heading_b): A at the config's start, B
    `distance` to its right (+x), every combination of A's heading, B's heading and the distance."""
    xa, ya = config.game.start_a
    rows = [(xa, ya, ha, xa + d, ya, hb) for ha in headings for hb in headings for d in distances]
    return np.asarray(rows, np.float32).T


class Record(NamedTuple):
    """Per step [steps, N]: the turn flags, whether the turn switched (held `min_turn_hold` steps), the positions
    and the headings of both agents."""

    turn_a: np.ndarray
    turn_b: np.ndarray
    switched: np.ndarray
    xa: np.ndarray
    ya: np.ndarray
    ha: np.ndarray
    xb: np.ndarray
    yb: np.ndarray
    hb: np.ndarray


@functools.partial(jax.jit, static_argnames=("config", "steps"))
def _play(genomes_a, genomes_b, start, keys, config: Config, steps: int):
    """Games of the row pairs genomes_a, genomes_b [N, D] from the placements `start` [6, N], noise of
    config.game.sensor_noise keyed by keys [N, 2]: evolution's layout (the batch on the trailing axis, noise drawn
    step by step, as `batch.evaluate.play_games`)."""
    n = genomes_a.shape[0]
    weights = game.pair_weights(genomes_a.T, genomes_b.T, config)
    agents = game.pair(vehicle.initial_state(start[0], start[1], start[2]),
                       vehicle.initial_state(start[3], start[4], start[5]))
    context = jnp.broadcast_to(network.initial_context(config.network)[:, None, None], (config.network.context, 2, n))
    state = game.GameState(agents, sensors.observe(agents, config.network, config.game).inputs, context)
    amplitude = config.game.sensor_noise

    def draw(t):
        return noise.at_step(keys, t, 2, network.N_INPUT, amplitude)

    def one_step(carry, t):
        s, noise_t = carry
        s, r = game.step(weights, s, noise_t, config)
        a = s.agents
        return (s, draw(t + 1)), (r.turn_a, r.turn_b, a.x[0], a.y[0], a.theta[0], a.x[1], a.y[1], a.theta[1])

    _, (ta, tb, *motion) = jax.lax.scan(one_step, (state, draw(0)), jnp.arange(steps, dtype=jnp.uint32))
    holder = jax.vmap(lambda x, y: fitness.turn_holder(x, y, config.game.min_turn_hold)[1], in_axes=1, out_axes=1)
    return (ta, tb, holder(ta, tb), *motion)


def play_from(genomes_a, genomes_b, start, keys, config: Config, steps: int, amplitude: float,
              batch: int) -> Record:
    """`_play` in calls of `batch` games (the last wraps round to the first rows: one compiled shape)."""
    n = len(genomes_a)
    games = config.replace(game={"sensor_noise": float(amplitude)})
    out = [np.empty((steps, n), dtype) for dtype in (bool, bool, bool, *[np.float32] * 6)]
    for first in range(0, n, batch):
        rows = np.arange(first, first + batch) % n
        part = _play(jnp.asarray(genomes_a[rows]), jnp.asarray(genomes_b[rows]), jnp.asarray(start[:, rows]),
                     jnp.asarray(keys[rows]), games, steps)
        keep = slice(0, min(batch, n - first))
        for o, v in zip(out, part):
            o[:, rows[keep]] = np.asarray(v)[:, keep]
    return Record(*out)


# --- classes of a stretch of game --------------------------------------------------------------------------------

def revolutions_about(x, y, cx, cy) -> np.ndarray:
    """Net revolutions of the trail x, y [steps, N] about the points cx, cy [N]: the unwrapped angle of the
    position seen from the centre, its last value less its first, over 2 pi."""
    angle = np.unwrap(np.arctan2(y - cy, x - cx), axis=0)
    return (angle[-1] - angle[0]) / (2 * np.pi)


def window_numbers(r: Record, start: int, end: int) -> dict:
    """The numbers `classify` reads of steps [start, end) of every game of a Record, each [N]: turn time, switches
    and each agent's net revolutions about the window's mean midpoint of the pair (both circle round one centre)."""
    s = slice(start, end)
    xa, ya, xb, yb = (np.asarray(v[s], np.float64) for v in (r.xa, r.ya, r.xb, r.yb))
    cx, cy = (xa.mean(0) + xb.mean(0)) / 2, (ya.mean(0) + yb.mean(0)) / 2
    return dict(turn_a=r.turn_a[s].sum(0), turn_b=r.turn_b[s].sum(0), switches=r.switched[s].sum(0),
                revolutions_a=revolutions_about(xa, ya, cx, cy), revolutions_b=revolutions_about(xb, yb, cx, cy),
                steps=end - start)


def classify(numbers: dict, p: dict) -> np.ndarray:
    """The class (module docstring) of each window from `window_numbers`' numbers: an array of CLASSES names."""
    ta, tb, sw, steps = (np.asarray(numbers[k], float) for k in ("turn_a", "turn_b", "switches", "steps"))
    total = ta + tb
    share_a = np.where(total > 0, ta / np.maximum(total, 1), 0.5)
    chase = sw <= p["chase_max_switches"]
    a = chase & (ta >= p["chase_turn_time"] * steps) & (share_a >= p["chase_share"])
    b = chase & (tb >= p["chase_turn_time"] * steps) & (1 - share_a >= p["chase_share"])
    circle = np.minimum(np.abs(numbers["revolutions_a"]), np.abs(numbers["revolutions_b"])) >= p["circle_revolutions"]
    mutual = (total <= p["mutual_turn_time"] * steps) & circle
    out = np.full(ta.shape, OTHER, dtype=object)
    out[mutual] = MUTUAL
    out[b] = B_CHASES
    out[a] = A_CHASES
    out[sw >= p["turn_taking_switches"] * steps / 1000] = TURN_TAKING
    return out


# --- one seed's base pairs ---------------------------------------------------------------------------------------

class Calm(NamedTuple):
    """The noise-free games of every pair from every start (pair-major: game m K + k is pair m from start k)."""

    start: np.ndarray  # the start grid [6, K]
    record: Record
    whole: np.ndarray  # each game's class over the window after the transient
    settled: np.ndarray  # the same class in both halves of the window and in the whole
    changes: np.ndarray  # the halves in two different chase classes


def calm_games(genomes_a, genomes_b, config: Config, p: dict) -> Calm:
    """Every pair (rows of genomes_a, genomes_b [M, D]) from every start of the grid, noise-free, classed."""
    start = start_grid(config, p["headings"], p["distances"])
    K, M, T, t0 = start.shape[1], len(genomes_a), p["steps"], p["transient"]
    pair = np.repeat(np.arange(M), K)
    keys = np.zeros((M * K, 2), np.uint32)  # noise-free: the keys are never read
    r = play_from(genomes_a[pair], genomes_b[pair], np.tile(start, M), keys, config, T, 0.0, BATCH)
    middle = (t0 + T) // 2
    whole, first, second = (classify(window_numbers(r, s, e), p) for s, e in ((t0, T), (t0, middle), (middle, T)))
    return Calm(start, r, whole, (whole == first) & (first == second),
                np.isin(first, CHASES) & np.isin(second, CHASES) & (first != second))


def orbits_of(r: Record, games, p: dict) -> list[dict]:
    """`periodicity.closed_orbits` of the games (indices into r) over the window after the transient, with the
    step before it, so that it has steps - transient + 1 points as a trail from the start has."""
    t0 = p["transient"]
    trail = lambda x, y: np.stack([x[t0 - 1:, games], y[t0 - 1:, games]], -1).transpose(1, 0, 2)
    return periodicity.closed_orbits(trail(r.xa, r.ya), trail(r.xb, r.yb), r.ha[t0 - 1:, games].T,
                                     r.hb[t0 - 1:, games].T, transient=0, tolerance=p["orbit_tolerance"],
                                     max_period=p["orbit_max_period"])


def noise_free_games(genomes_a, genomes_b, config: Config, p: dict) -> list[dict]:
    """Per pair (rows of genomes_a, genomes_b [M, D]): every start's class, whether it settled or changed
    attractor, and which chase classes are closed-orbit attractors (module docstring)."""
    calm = calm_games(genomes_a, genomes_b, config, p)
    K, M = calm.start.shape[1], len(genomes_a)
    whole, settled, changes = calm.whole, calm.settled, calm.changes
    out = []
    for m in range(M):
        games = slice(m * K, (m + 1) * K)
        attractors, orbits = [], {}
        for c in CHASES:
            chosen = np.flatnonzero(settled[games] & (whole[games] == c))[:p["orbit_games"]] + m * K
            if not len(chosen):
                continue
            found = orbits_of(calm.record, chosen, p)
            orbits[c] = [dict(start=int(g - m * K), period=f["period"], kind=f["kind"]) for g, f in zip(chosen, found)]
            if any(f["periodic"] for f in found):
                attractors.append(c)
        counts = {c: int(np.sum(settled[games] & (whole[games] == c))) for c in CLASSES}
        out.append(dict(classes="".join(CODES[c] for c in whole[games]), settled=int(settled[games].sum()),
                        changes_attractor=int(changes[games].sum()), settled_counts=counts, orbits=orbits,
                        attractors=attractors))
    return out


def noise_levels(config: Config, p: dict) -> list[float]:
    """The registered noise levels, "evolution" read as the config's sensor noise."""
    return [config.game.sensor_noise if x == "evolution" else float(x) for x in p["noise_levels"]]


def noisy_classes(genomes_a, genomes_b, config: Config, p: dict, amplitude: float, seed: int) -> np.ndarray:
    """The class of each window [M R, windows] of `noisy_repeats` games per pair (pair-major) from the evolution's
    start with sensor noise of `amplitude`, keyed by `seed`."""
    R, M, T, w = p["noisy_repeats"], len(genomes_a), p["noisy_steps"], p["noisy_window"]
    g = config.game
    start = np.tile(np.asarray([[*g.start_a, g.heading_a, *g.start_b, g.heading_b]], np.float32).T, M * R)
    pair = np.repeat(np.arange(M), R)
    keys = np.asarray(jax.random.split(jax.random.PRNGKey(seed), M * R))
    r = play_from(genomes_a[pair], genomes_b[pair], start, keys, config, T, amplitude, NOISY_BATCH)
    return np.stack([classify(window_numbers(r, s, s + w), p) for s in range(0, T - w + 1, w)], 1)


def chase_moves(sequence) -> list[tuple[str, str]]:
    """The changes of chase class along a game's windows: successive windows among those in a chase class (the
    others skipped) that are in two different chase classes."""
    chased = [c for c in sequence if c in CHASES]
    return [(x, y) for x, y in zip(chased, chased[1:]) if x != y]


def noisy_games(genomes_a, genomes_b, config: Config, p: dict, amplitude: float, seed: int) -> list[dict]:
    """Per pair: the class of each window of each game with sensor noise of `amplitude`, and whether noise carried
    it from one chase class to another within a game (module docstring)."""
    R = p["noisy_repeats"]
    classes = noisy_classes(genomes_a, genomes_b, config, p, amplitude, seed)
    out = []
    for m in range(len(genomes_a)):
        sequences = classes[m * R:(m + 1) * R]
        moves = [sorted({f"{x}->{y}" for x, y in chase_moves(seq)}) for seq in sequences]
        visited = sorted({c for c in sequences.ravel() if c in CHASES})
        out.append(dict(windows={c: int(np.sum(sequences == c)) for c in CLASSES}, visited=visited,
                        transitions=sorted({t for game_moves in moves for t in game_moves}),
                        games_with_transitions=int(sum(bool(x) for x in moves))))
    return out


def measure_pairs(genomes_a, genomes_b, generations, config: Config, p: dict, seed: int) -> list[dict]:
    """Both measures of every pair, one row each: the generation, the noise-free and the noisy result, and the
    pair's verdicts (multistable: >= 2 attractors; three: all three and no game changes attractor;
    transitions; three_with_transitions)."""
    calm = noise_free_games(genomes_a, genomes_b, config, p)
    levels = noise_levels(config, p)
    noisy = [noisy_games(genomes_a, genomes_b, config, p, level, seed) for level in levels]
    rows = []
    for i, (g, c) in enumerate(zip(generations, calm)):
        n = {f"{level:g}": games[i] for level, games in zip(levels, noisy)}
        three = len(c["attractors"]) == len(CHASES) and c["changes_attractor"] == 0
        moves = any(x["games_with_transitions"] > 0 for x in n.values())
        rows.append(dict(generation=int(g), noise_free=c, noisy=n, attractors=len(c["attractors"]),
                         multistable=len(c["attractors"]) >= 2, three_attractors=bool(three),
                         transitions=bool(moves), three_with_transitions=bool(three and moves)))
    return rows


def measure_seed(run, plan: dict, measure: dict) -> dict:
    """The addendum's measure on one seed's base sample (the plan's base_step), one row per pair."""
    last = int(run.generations[-1])
    generations = list(range(0, last + 1, plan["sampling"]["base_step"]))
    a, b = best_pairs(run, generations)
    return dict(seed=run.seed, generations=generations,
                pairs=measure_pairs(a, b, generations, run.config, measure, run.seed))


def seed_counts(measured: dict) -> dict:
    """A seed's pair counts: with >= 1, >= 2 (multistable) and 3 closed-orbit attractors, with noise-driven
    transitions, with three attractors and transitions (the row's pairs), and (reported, not decided) whose noisy
    games visit all three chase classes, attractors or not."""
    rows = measured["pairs"]
    return dict(pairs=len(rows), with_attractor=sum(r["attractors"] >= 1 for r in rows),
                multistable=sum(r["multistable"] for r in rows), three=sum(r["three_attractors"] for r in rows),
                transitions=sum(r["transitions"] for r in rows),
                three_with_transitions=sum(r["three_with_transitions"] for r in rows),
                noisy_visits_three=sum(any(len(v["visited"]) == len(CHASES) for v in r["noisy"].values())
                                       for r in rows))


# --- the figure ---------------------------------------------------------------------------------------------------

LABELS = {A_CHASES: "A chases B", B_CHASES: "B chases A", MUTUAL: "mutual chase", TURN_TAKING: "turn-taking",
          OTHER: "other"}


def pair_figure(genome_a, genome_b, config: Config, p: dict, seed: int, title: str):
    """The paper's kind of figure for one pair: for each chase class, the settled noise-free trail of the first
    start (in grid order, among the `orbit_games` the measure checks) that settles on it as a closed orbit, else
    of the first that settles on it; below, the class of every window of the noisy
    game (of the registered levels and repeats) with the most changes of chase class. Returns (figure, numbers)."""
    from tt_jax.study.common import figure

    a, b = np.asarray(genome_a)[None], np.asarray(genome_b)[None]
    calm = calm_games(a, b, config, p)
    start, r, whole, settled = calm.start, calm.record, calm.whole, calm.settled
    K, t0 = start.shape[1], p["transient"]
    fig, axes = figure(2, 3, figsize=(13, 8.5), gridspec_kw=dict(height_ratios=[3, 1.4]))
    numbers = dict(title=title, noise_free={}, noisy=None)
    for ax, c in zip(axes[0], CHASES):
        chosen = np.flatnonzero(settled & (whole == c))
        ax.set_aspect("equal")
        ax.set_xticks([]), ax.set_yticks([])
        if not len(chosen):
            ax.set_title(f"{LABELS[c]}: no start settles here", fontsize=10)
            numbers["noise_free"][c] = dict(starts=0)
            continue
        checked = chosen[:p["orbit_games"]]  # the games the measure checks: the first closed one, else the first
        found = orbits_of(r, checked, p)
        i = next((i for i, f in enumerate(found) if f["periodic"]), 0)
        k, orbit = int(checked[i]), found[i]
        window = slice(t0 - 1, p["steps"])
        ax.plot(r.xa[window, k], r.ya[window, k], lw=0.8, color="tab:blue", label="A")
        ax.plot(r.xb[window, k], r.yb[window, k], lw=0.8, color="tab:orange", label="B")
        shape = (f"closed orbit, period {orbit['period']:.1f} steps" if orbit["periodic"]
                 else f"not closed ({orbit['kind']})")
        heading = lambda h: f"{np.degrees(h):.0f}°"
        ax.set_title(f"{LABELS[c]}: {len(chosen)} of {K} starts\n{shape}\nstart: A {heading(start[2, k])}, "
                     f"B {heading(start[5, k])}, {start[3, k] - start[0, k]:.0f} apart", fontsize=9)
        ax.legend(fontsize=8, loc="upper right")
        numbers["noise_free"][c] = dict(starts=len(chosen), shown=k, periodic=orbit["periodic"],
                                        period=orbit["period"], kind=orbit["kind"])
    # the noisy game with the most changes of chase class
    R, w = p["noisy_repeats"], p["noisy_window"]
    best = None
    for level in noise_levels(config, p):
        for i, seq in enumerate(noisy_classes(a, b, config, p, level, seed)):
            changes = len(chase_moves(seq))
            if best is None or changes > best[0]:
                best = (changes, level, i, seq)
    changes, level, i, seq = best
    axes[1, 0].remove(), axes[1, 2].remove()
    ax = axes[1, 1]
    ax.set_position([0.08, 0.08, 0.86, 0.22])
    order = [A_CHASES, B_CHASES, MUTUAL, TURN_TAKING, OTHER]
    y = [order.index(c) for c in seq]
    ax.step(np.arange(len(seq) + 1) * w, y + y[-1:], where="post", color="k", lw=1)
    ax.set_yticks(range(len(order)), [LABELS[c] for c in order], fontsize=8)
    ax.set_xlabel("step of the noisy game (class of each window of %d steps)" % w)
    ax.set_title(f"noise {level:g}, game {i + 1} of {R}: {changes} changes of chase class", fontsize=9)
    fig.suptitle(title, fontsize=11)
    numbers["noisy"] = dict(level=level, game=i, changes=int(changes), classes="".join(CODES[c] for c in seq))
    return fig, numbers
