"""Paper section 4.1, noise: is a noise-free game's trail a closed orbit (the "circular attractor" in which one
agent never gets the turn) or not? A pure NumPy measure on recorded trails; it replays nothing itself
(`tt_jax.turn_taking.analysis.trails.trails` gives the trails).

The state. The pair's state at step t is the 4-vector of both agents' absolute positions,
    X(t) = (x_A, y_A, x_B, y_B)(t),
optionally with both headings appended as L (cos theta, sin theta) per agent (L = `heading_scale` units per
radian; see below), and distances are Euclidean in that space. Absolute positions, not the relative vector B - A
alone: the relative vector comes back when the two agents circle each other while the circle drifts across the
arena (a helix in space-time), and that is not the closed trail the paper draws; the absolute state contains
the relative one (|d(B - A)| <= sqrt(2) |dX|), so a closed absolute orbit is closed in every frame. The
headings are optional because a noise-free trail whose positions repeat has repeating velocities, so the
headings follow (up to the agents' freedom to reverse, which the heading term catches). The neural context
units are not in the state: `closed_orbit` works from the trails alone, and the motors are the networks'
output, so a network state that does not repeat moves the trail off its earlier loop unless the difference
never reaches the motors.

The window. Steps t in [transient, T): the game's first `transient` steps are the approach to the attractor.
Default 400 of a 1000-step game: twice the 200 steps the evidence rows (docs/results/evidence) discard before
their Lyapunov exponents, past the approach of the best pairs of docs/runs to their circle, chase or roam in
their plotted trails, and it leaves a window of W = 601 points (T = 1001 with the start). Some orbits settle
later or have longer periods than such a window can show (below); give longer games and a longer transient
for those (3000 steps, transient 1000, max_period 1000 close 3 of the 19 one-sided noise-induced best pairs of
seeds 0-1 where 1000 steps close 1).

The return distance at lag p. With the one-step phase slack of the piecewise-linear trail X~(s) (straight
lines between consecutive steps),
    R(p) = max over t in the window with t + p in the window of  min over s in [t - 1, t + 1] |X(t + p) - X~(s)|,
the farthest that the state p steps later lies from the trail it had near t. Without the slack this is
max_t |X(t + p) - X(t)| (reported as `return_distance_exact`), which is exact for an orbit that repeats after
an integer number of steps. The slack is there because the model is a continuous vehicle under a controller
updated once per step: its circular attractor can be an invariant circle traced with a period that is not a
whole number of steps (a continuous circle of 37.3 steps comes back 0.3 steps of travel, up to 3 units, away
from X(t) at lag 37, forever), and the closed trail is what the paper describes. The one closed best pair of
seed 0 at 1000 steps (generation 6600) is such a circle: R = 0.7 at lag 111 (period 110.27, three loops), while
the exact distance there is 7.9 units. A slack of one step allows
no more than that: every point of the window must come back onto the trail within one step of its phase.
The nearest point's time offset delta in [-1, 1] gives the period estimate p - mean_t delta (fractional).

The period. Lags p in [min_period, max_period]. R(1) = 0 by construction (X(t + 1) is on the slack segment),
and R is small at every short lag of a slow trail, so a lag counts as a return only after the state has left
its own neighbourhood: some q <= p with R(q) > `excursion` * tolerance. The period is read from the first run
of consecutive such lags with R(p) <= tolerance: at the lag of least R in that run, as p - mean delta (an exact
cycle of period P has R = 0 at P - 1, P and P + 1, all giving P). The first run, not the global minimum, so
the fundamental period is reported and not a multiple of it. `return_distance` is R at that lag where there is
a run, else the least R over the lags that count (the measure behind the verdict). max_period defaults to 300,
at most (W - 1) // 2, so that every phase of a candidate cycle is compared at least once (the window holds two
periods); an orbit of a longer period is reported not periodic, since the window cannot show that it repeats.

The drift. The centre of the orbit (mean of both agents' positions over one period, P = round(period); where no
period is found, over the lag of R's deepest dip, `lag`, a near return that misses the tolerance, if R comes
back down anywhere, else over max_period steps) at the start of the window against its end:
    drift = |centre(last P steps of the window) - centre(first P steps)|.
An exact cycle has drift 0 (to float error); a cycle that creeps by less than the tolerance per period, but
accumulates over the window, is not closed.

The verdict. periodic = a period is found (R <= tolerance) and drift <= tolerance and the pair is not at rest.
`stationary`: both agents stay within `tolerance` of their mean position over the window (a fixed point, not a
cycle, so not periodic). The tolerance defaults to 2 units: the model's agents travel up to ~10 units a step
(~14 in the 4-vector when both do), its rear scope reaches 100 units, and the orbits of docs/runs are tens to
hundreds of units across; 2 units is a fifth of one step's travel and 2 % of the scope, far above float32
error and the slack's chord error (R (1 - cos(pi / P)): 0.4 units for a circle of radius 50 and period 37),
and far below anything the agents could sense as a different place.

The heading term. With headings, each agent adds L (cos theta, sin theta): a heading error delta costs
2 L sin(delta / 2) ~ L delta, the displacement of a point L units ahead of the agent. L = 10 (one step's top
travel): a heading off by 0.2 rad (11 degrees) weighs like 2 units of position.

Circling numbers (over the window): separation_mean and separation_std (distance between the agents),
radius_mean (mean distance of the agents from the window's pair centre), turns_a and turns_b (net revolutions
of each agent's direction of motion: ~ W / period for an agent that circles), and extent (the largest distance
of either agent from its mean position). `circling` is the weaker, geometric reading of the paper's circular
attractor, closed or not: both agents make at least one net revolution in the window and the centre stays put,
drift <= max(tolerance, 0.1 radius_mean). A quasi-periodic rosette or a wobbling circle is circling but not
periodic; a closed orbit is circling unless it is a figure eight (net turns ~ 0) or the like.
"""

from __future__ import annotations

import math

import numpy as np

TRANSIENT = 400
TOLERANCE = 2.0
MAX_PERIOD = 300
MIN_PERIOD = 2
EXCURSION = 2.0
HEADING_SCALE = 10.0
CIRCLING_DRIFT = 0.1


def _state(trails_a, trails_b, heading_a, heading_b, heading_scale):
    a, b = np.asarray(trails_a, dtype=np.float64), np.asarray(trails_b, dtype=np.float64)
    if a.ndim != 3 or a.shape[-1] != 2 or a.shape != b.shape:
        raise ValueError(f"trails must be [G, T, 2] each and of one shape, got {a.shape} and {b.shape}")
    parts = [a, b]
    if (heading_a is None) != (heading_b is None):
        raise ValueError("give both headings or neither")
    if heading_a is not None:
        for h in (heading_a, heading_b):
            h = np.asarray(h, dtype=np.float64)
            if h.shape != a.shape[:2]:
                raise ValueError(f"headings must be [G, T] like the trails' {a.shape[:2]}, got {h.shape}")
            parts.append(heading_scale * np.stack([np.cos(h), np.sin(h)], -1))
    return a, b, np.concatenate(parts, -1)


def _nearest_on_segment(q, start, end):
    """Distance from points q to the segments [start, end] (all [..., K]) and the nearest point's position on
    the segment, 0 at start to 1 at end."""
    d = end - start
    dd = np.sum(d * d, axis=-1)  # elementwise, not einsum or BLAS, so no machine's kernel changes the last bit
    lam = np.where(dd > 0, np.sum((q - start) * d, axis=-1) / np.where(dd > 0, dd, 1.0), 0.0)
    lam = np.clip(lam, 0.0, 1.0)
    return np.linalg.norm(q - (start + lam[..., None] * d), axis=-1), lam


def return_curves(X, max_period: int):
    """For states X [G, W, K], lags p = 1..max_period: R(p) with the one-step phase slack, the exact
    max_t |X(t + p) - X(t)|, and the mean phase offset delta of the nearest trail point; each [G, max_period]."""
    G, W, _ = X.shape
    R, exact, offset = (np.empty((G, max_period)) for _ in range(3))
    for p in range(1, max_period + 1):
        n = W - p  # t = 0 .. n - 1
        q, here = X[:, p:], X[:, :n]
        fwd, lam = _nearest_on_segment(q, here, X[:, 1:n + 1])
        back, mu = _nearest_on_segment(q[:, 1:], X[:, :n - 1], here[:, 1:])  # from t - 1 to t, for t >= 1
        back = np.concatenate([np.full((G, 1), np.inf), back], 1)
        mu = np.concatenate([np.ones((G, 1)), mu], 1)
        use_back = back < fwd
        d = np.where(use_back, back, fwd)
        delta = np.where(use_back, mu - 1.0, lam)
        R[:, p - 1] = d.max(1)
        offset[:, p - 1] = delta.mean(1)
        exact[:, p - 1] = np.linalg.norm(q - here, axis=-1).max(1)
    return R, exact, offset


def _turns(pos):
    """Net revolutions of the direction of motion along pos [G, W, 2] (steps with no motion are skipped)."""
    v = np.diff(pos, axis=1)
    moving = np.linalg.norm(v, axis=-1) > 1e-9
    out = np.empty(len(pos))
    for g in range(len(pos)):
        ang = np.arctan2(v[g, moving[g], 1], v[g, moving[g], 0])
        out[g] = (np.unwrap(ang)[-1] - ang[0]) / (2 * np.pi) if len(ang) > 1 else 0.0
    return out


def closed_orbits(trails_a, trails_b, heading_a=None, heading_b=None, transient: int = TRANSIENT,
                  tolerance: float = TOLERANCE, max_period: int = MAX_PERIOD, min_period: int = MIN_PERIOD,
                  excursion: float = EXCURSION, heading_scale: float = HEADING_SCALE) -> list[dict]:
    """`closed_orbit` for G games at once: trails [G, T, 2] each, headings [G, T] each or None; one dict per
    game. The return curves are computed for all games together, one lag at a time."""
    a, b, X = _state(trails_a, trails_b, heading_a, heading_b, heading_scale)
    G, T, _ = X.shape
    if not 0 <= transient < T - 2:
        raise ValueError(f"transient {transient} leaves no window in a trail of {T} points")
    a, b, X = a[:, transient:], b[:, transient:], X[:, transient:]
    W = T - transient
    top = min(int(max_period), (W - 1) // 2)
    if top < max(min_period, 2):
        raise ValueError(f"a window of {W} points cannot hold two periods of {min_period} steps or more")
    finite = np.isfinite(X).all(axis=(1, 2))
    Xf = np.where(finite[:, None, None], X, 0.0)
    R, exact, offset = return_curves(Xf, top)
    lags = np.arange(1, top + 1)
    left = np.maximum.accumulate(R, axis=1) > excursion * tolerance  # the state has left its neighbourhood
    counts = left & (lags >= min_period)[None]

    centre = lambda pos: pos.mean(axis=-2)  # [..., n, 2] -> [..., 2]
    pair = 0.5 * (a + b)
    sep = np.linalg.norm(b - a, axis=-1)
    mid = centre(pair)[:, None]
    radius = 0.5 * (np.linalg.norm(a - mid, axis=-1) + np.linalg.norm(b - mid, axis=-1))
    extent = np.maximum(np.linalg.norm(a - centre(a)[:, None], axis=-1).max(1),
                        np.linalg.norm(b - centre(b)[:, None], axis=-1).max(1))
    turns_a, turns_b = _turns(np.where(finite[:, None, None], a, 0.0)), _turns(np.where(finite[:, None, None], b, 0.0))

    out = []
    for g in range(G):
        if not finite[g]:
            out.append(dict(periodic=False, period=None, lag=None, candidate_period=None, return_distance=float("nan"),
                            return_distance_exact=float("nan"), drift=float("nan"), stationary=False, kind="invalid",
                            circling=False,
                            separation_mean=float("nan"), separation_std=float("nan"), radius_mean=float("nan"),
                            turns_a=float("nan"), turns_b=float("nan"), extent=float("nan"), window=W, max_period=top))
            continue
        ok = counts[g] & (R[g] <= tolerance)
        period = lag = None
        if ok.any():
            first = int(np.argmax(ok))
            end = first + int(np.argmin(ok[first:])) if not ok[first:].all() else top
            lag = first + int(np.argmin(R[g, first:end])) + 1  # 1-based lag of least R in the first run
            period = float(lag - offset[g, lag - 1])
            rd = float(R[g, lag - 1])
        else:  # the least R over the lags that count (inf where the state never leaves its neighbourhood)
            rd = float(np.min(np.where(counts[g], R[g], np.inf)))
            i = int(np.argmin(np.where(counts[g], R[g], np.inf)))
            if counts[g, i] and i + 1 < top and R[g, i] < R[g, :i].max(initial=0.0) and R[g, i] <= R[g, i + 1]:
                lag = i + 1  # a real dip: R came back down there, though not to the tolerance
        P = min(max(int(round(period)), 1), W) if period is not None else (lag or top)
        shift = centre(pair[g, W - P:]) - centre(pair[g, :P])
        drift = math.sqrt(math.fsum((shift * shift).tolist()))  # np.linalg.norm of a vector is the BLAS's
        stationary = bool(extent[g] < tolerance)
        periodic = bool(period is not None and drift <= tolerance and not stationary)
        kind = ("fixed point" if stationary else "closed" if periodic else
                "drifting" if period is not None else "open")
        circling = bool(not stationary and min(abs(turns_a[g]), abs(turns_b[g])) >= 1
                        and drift <= max(tolerance, CIRCLING_DRIFT * radius[g].mean()))
        out.append(dict(
            periodic=periodic, period=period if periodic else None, lag=lag,
            candidate_period=period, return_distance=rd,
            return_distance_exact=(float(exact[g, lag - 1]) if lag else
                                   float(np.min(np.where(counts[g], exact[g], np.inf)))),
            drift=drift, stationary=stationary, kind=kind, circling=circling,
            separation_mean=float(sep[g].mean()), separation_std=float(sep[g].std()),
            radius_mean=float(radius[g].mean()), turns_a=float(turns_a[g]), turns_b=float(turns_b[g]),
            extent=float(extent[g]), window=W, max_period=top))
    return out


def closed_orbit(trail_a, trail_b, heading_a=None, heading_b=None, transient: int = TRANSIENT,
                 tolerance: float = TOLERANCE, max_period: int = MAX_PERIOD, min_period: int = MIN_PERIOD,
                 excursion: float = EXCURSION, heading_scale: float = HEADING_SCALE) -> dict:
    """Is one noise-free game's trail (trail_a, trail_b: [T, 2] positions per step, the start first; headings
    [T] or None) a closed orbit? The measure, the state and the defaults are defined in the module docstring.

    Returns a dict:
      periodic               bool: a closed orbit (period found, drift <= tolerance, not at rest)
      period                 its period in steps (fractional, from the phase offsets), or None
      lag                    the integer lag the period was read at; where there is no period, the lag of R's
                             deepest dip if R comes back down anywhere (a near return), else None
      candidate_period       the period where R <= tolerance but the verdict failed on drift (else = period)
      return_distance        R at that lag, or the least R over the lags that count: the measure behind the verdict
      return_distance_exact  max_t |X(t + lag) - X(t)| at that lag, without phase slack (or its least value)
      drift                  how far the orbit's centre moved from the window's first period to its last
      stationary             both agents within tolerance of their mean position (a fixed point)
      kind                   "closed", "drifting" (returns within a period but its centre moves), "open"
                             (never returns within max_period), "fixed point" or "invalid" (non-finite trail)
      circling               both agents turn a net revolution or more about a centre that stays put
      separation_mean/std, radius_mean, turns_a, turns_b, extent   circling numbers (module docstring)
      window, max_period     the window's number of points and the largest lag tried
    """
    one = lambda h: None if h is None else np.asarray(h)[None]
    return closed_orbits(np.asarray(trail_a)[None], np.asarray(trail_b)[None], one(heading_a), one(heading_b),
                         transient=transient,
                         tolerance=tolerance, max_period=max_period, min_period=min_period, excursion=excursion,
                         heading_scale=heading_scale)[0]
