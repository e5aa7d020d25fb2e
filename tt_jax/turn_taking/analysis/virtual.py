"""Paper section 4.3, live against recorded interaction. Play A against B live and record B's trail; replay A
against the recording (a *virtual* B that moves as before but no longer reacts); then perturb at step t0, once
with the live B and once with the virtual B, and follow how far A's trail departs from the unperturbed one and
whether the turn-taking goes on.

`perturbation_batch` (many pairs at once) reads the paper's "small noise introduced at 340
time steps" six ways (TARGETS). Each is a set of per-step arrays (`Perturbation`): the offset of B's recorded
position seen by A and the rotation of its recorded heading (levels, 0 before t0), a kick on A's inputs, and a
flag that re-simulates B open-loop. The virtual B at step t is the recording plus the levels at t; the live B
is displaced after each step by the *change* of the levels at that step, so that a live B that did not react
would move exactly as the perturbed recording (for positions: the vehicle's dynamics do not depend on where
it is), and what separates live from virtual is only B's reaction. With u a random unit vector, s the
strength in distance units and R the body radius (vehicle.radius):
- "trail":     offset s u from t0 on (the paper's: the live B displaced once, after step t0, and going on from
               there; the recorded trail shifted by the same vector from t0 on);
- "blip":      offset s u at t0 only, the recording intact after it; live: B displaced by s u after step t0
               and by -s u after step t0 + 1 (one step away and back: with its own motion in between, and not
               the same as "trail", which keeps the live B where the kick put it);
- "noise":     offset s e_t at every step t >= t0, e_t independent unit vectors (uniform direction, fixed
               length s, not Gaussian); live: B displaced by s (e_t - e_{t-1}) after each step, i.e. jittered
               about where its own motion takes it, by the same vectors (the jitter does not accumulate);
- "heading":   B's recorded heading rotated by +-s / R rad at every step t >= t0, the sign independent each
               step (a rotation that moves the body's rim, at distance R, by s), its position as recorded; live:
               B's heading jittered likewise about its own (its motion then follows the jittered heading);
- "open_loop": B's heading turned by +-s / R at t0 (the sign random), then B re-simulated from that state with
               its recorded motor forces (f1, f2 of the live game, step by step): its trail bends away from the
               recording, turned about B's place at t0. (Turned, not displaced: the vehicle's equations do not
               depend on position, so a displaced B replaying its forces would only be the shifted "trail".)
               live: B turned at t0 and going on, reacting;
- "senses":    A's three inputs kicked at t0 only by (s / d0) v, v uniform in [-1, 1]^3, d0 the distance scale
               of the inputs (network.distance_scale): a displacement s of B at distance ~d0 moves A's bearing
               and distance inputs by about s / (2 pi d0) and s / (4 d0), so s / d0 bounds the kick that s
               would give (the same for live and virtual).
The random vectors depend on (pair id, t0, repeat) only: the same for every strength and target (common
random numbers), so a strength's effect is not confounded with a new direction.

`perturbation_study` (one pair, the command line's `virtual`) is perturbation_batch of that pair alone (it
once was a second implementation, with its own game loop, `_play`, and its own summary and
figure). What changed for it:
- "trail" is as before; "senses" keeps its unit when it is the only target: the strengths are sizes of the
  kick on A's inputs (kick = size v), passed on as distances size x d0;
- the random directions are the batch's (above: shared by every strength); before, every (t0, strength,
  repeat) drew its own from PRNGKey(seed), so the same seed now gives other cases;
- a case recovers by the batch's rule (perturbation_batch: enough role switches after t0 + settle, and only
  where the unperturbed game has some there); before, by its switches and its turn performance over every
  step after t0, each at least half the unperturbed game's, with no settling time and every case assessed;
- the result is perturbation_batch's (pair axis of length 1: `pair_summary`, `plot_batch` read it): the
  departure of each case reduced to its times to divergence and final and largest departure, and median
  curves, instead of every case's departure at every step; the per-case turn performance is gone.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.config import ConfigError
from tt_jax.study.common import figure
from tt_jax.turn_taking.model import fastmath, fitness, game, network, sensors, vehicle


def recorded_partner_step(weights, me: vehicle.VehicleState, y, context, partner: vehicle.VehicleState, config,
                          live: int = 0):
    """One neural step of one live agent (index `live`: 0 for A, 1 for B) against its partner's recorded state
    after the step: (both vehicles [2], sensors.View of both, the live agent's network.NetOutput). `y` [3] and
    `context` [L] are the live agent's inputs and c(t - 1); the partner does not react, it is where it was."""
    net, veh = config.network, config.vehicle
    out = network.step(weights, y, context, net, veh)
    moved = vehicle.advance(me, out.f1, out.f2, veh)
    agents = game.pair(moved, partner) if live == 0 else game.pair(partner, moved)
    return agents, sensors.observe(agents, net, config.game), out


# --- every pair at once: six readings of the paper's perturbation -----------------------------------------------

TARGETS = ("trail", "blip", "noise", "heading", "open_loop", "senses")
PARTNERS = ("live", "virtual")
THRESHOLD = 20.0  # distance units of departure that count as divergence (see perturbation_batch)
SETTLE = 100  # steps after t0 before role switches count towards recovery
RECOVER_FRACTION = 0.5  # share of the unperturbed game's role switches (after t0 + SETTLE) that counts as recovered
DIVERGENCE_THRESHOLDS = (5.0, 20.0, 50.0)  # the time to divergence is also given at these departures (the claims table)
MIN_BASE_SWITCHES = 2  # fewer unperturbed switches after t0 + SETTLE: nothing to recover, the case is not assessable


class Perturbation(NamedTuple):
    """The per-step arrays of one perturbed game (fields [steps, ...]); all zero / False: no perturbation."""

    offset: jax.Array  # [steps, 2] displacement of B's recorded position as A sees it (a level; live: its steps)
    heading: jax.Array  # [steps] rotation of B's recorded heading, rad (a level; live: its steps)
    kick: jax.Array  # [steps, 3] added to A's inputs
    open_loop: jax.Array  # [steps] bool: the virtual B advanced from its previous state by its recorded forces


def no_perturbation(steps: int) -> Perturbation:
    return Perturbation(jnp.zeros((steps, 2)), jnp.zeros(steps), jnp.zeros((steps, 3)), jnp.zeros(steps, bool))


def _rotate(theta, angle):
    """theta + angle, wrapped; theta itself (bitwise) where angle is 0."""
    return jnp.where(angle == 0, theta, fastmath.wrap(theta + angle))


def live_game(weights, p: Perturbation, config):
    """The live game under p: after each step t, B is displaced by offset(t) - offset(t - 1) and turned by
    heading(t) - heading(t - 1); A's inputs get kick(t). Returns (both vehicles after each step, fields
    [steps, 2], turn flags [steps, 2], B's motor forces f1, f2 [steps]): with p zero, B's recording."""
    net, veh = config.network, config.vehicle

    def step(carry, xs):
        s, last_offset, last_heading = carry
        offset, heading, kick = xs
        out = network.step(weights, s.inputs + jnp.stack([kick, jnp.zeros_like(kick)], axis=1), s.context, net, veh)
        agents = vehicle.advance(s.agents, out.f1, out.f2, veh)
        shift = offset - last_offset
        agents = agents._replace(x=agents.x.at[1].add(shift[0]), y=agents.y.at[1].add(shift[1]),
                                 theta=agents.theta.at[1].set(_rotate(agents.theta[1], heading - last_heading)))
        view = sensors.observe(agents, net, config.game)
        return ((game.GameState(agents, view.inputs, out.context), offset, heading),
                (agents, view.turn, out.f1[1], out.f2[1]))

    start = (game.initial_game_state(config), jnp.zeros(2), jnp.zeros(()))
    return jax.lax.scan(step, start, (p.offset, p.heading, p.kick))[1]


def virtual_game(weights_a, recorded_b: vehicle.VehicleState, forces_b, p: Perturbation, config,
                 open_loop: bool = False):
    """A (live, inputs + kick(t)) against B's recording [steps] shifted by offset(t) and turned by heading(t).
    With `open_loop`, where p.open_loop B is instead re-simulated: advanced from the B that A saw at the step
    before by its recorded forces forces_b = (f1, f2) [steps]. Returns (A's vehicle after each step, fields
    [steps], turn flags [steps, 2], the B that A saw, fields [steps]).

    The re-simulated B is carried as the recording plus a difference: B(t) = rec(t) + [advance(B(t - 1), F(t))
    - advance(rec(t - 1), F(t))], both advances one vectorised call (the same instructions on both lanes), so
    that an unperturbed B(t - 1) = rec(t - 1) gives back rec(t) bitwise. A plain advance(rec(t - 1), F(t))
    matches rec(t) only to float32 rounding (~1e-7 in heading, speed and turn rate: XLA compiles the vehicle
    step differently inside the live game's fused step), which a chaotic A amplifies."""
    veh = config.vehicle

    def step(carry, xs):
        a, inputs, context, last_b, last_rec = carry
        b_t, f1, f2, offset, heading, kick, open_t = xs
        b = b_t._replace(x=b_t.x + offset[0], y=b_t.y + offset[1], theta=_rotate(b_t.theta, heading))
        if open_loop:
            both = vehicle.advance(game.pair(last_b, last_rec), f1, f2, veh)
            moved, replayed = game.agent(both, 0), game.agent(both, 1)
            resimulated = vehicle.VehicleState(
                x=b_t.x + (moved.x - replayed.x), y=b_t.y + (moved.y - replayed.y),
                theta=_rotate(b_t.theta, fastmath.wrap(moved.theta - replayed.theta)),
                v=b_t.v + (moved.v - replayed.v), omega=b_t.omega + (moved.omega - replayed.omega))
            b = jax.tree.map(lambda m, r: jnp.where(open_t, m, r), resimulated, b)
        agents, view, out = recorded_partner_step(weights_a, a, inputs + kick, context, b, config)
        return ((game.agent(agents, 0), view.inputs[:, 0], out.context, b, b_t),
                (game.agent(agents, 0), view.turn, b))

    s = game.initial_game_state(config)
    b0 = game.agent(s.agents, 1)
    start = (game.agent(s.agents, 0), s.inputs[:, 0], s.context[:, 0], b0, b0)
    return jax.lax.scan(step, start, (recorded_b, *forces_b, p.offset, p.heading, p.kick, p.open_loop))[1]


def perturbations(key, targets, times, strengths, repeats: int, steps: int, config) -> Perturbation:
    """The perturbations of one pair, fields [targets, times, strengths, repeats, steps, ...] (module docstring);
    the random vectors of (t0, repeat) come from fold_in(fold_in(key, t0), repeat)."""
    times, strengths = jnp.asarray(times), jnp.asarray(strengths, jnp.float32)
    t = jnp.arange(steps)

    def randoms(t0, r):
        k = jax.random.split(jax.random.fold_in(jax.random.fold_in(key, t0), r), 5)
        angle = lambda k, shape: jax.random.uniform(k, shape, minval=-np.pi, maxval=np.pi)
        unit = lambda a: jnp.stack([jnp.cos(a), jnp.sin(a)], -1)
        return (unit(angle(k[0], ())), unit(angle(k[1], (steps,))),
                jnp.where(jax.random.bernoulli(k[2], 0.5, (steps,)), 1.0, -1.0),
                jax.random.uniform(k[3], (3,), minval=-1.0, maxval=1.0),
                jnp.where(jax.random.bernoulli(k[4], 0.5), 1.0, -1.0))

    u, e, sign, v, turn = jax.vmap(lambda t0: jax.vmap(lambda r: randoms(t0, r))(jnp.arange(repeats)))(
        times
    )  # [T, R, ...]
    after = (t[None, :] >= times[:, None]).astype(jnp.float32)[:, None, None, :]  # [T, 1(S), 1(R), steps]
    at = (t[None, :] == times[:, None]).astype(jnp.float32)[:, None, None, :]
    s = strengths[None, :, None, None]  # [1, S, 1, 1]
    shape = (len(times), len(strengths), repeats, steps)
    zero2, zero1, zero3 = jnp.zeros(shape + (2,)), jnp.zeros(shape), jnp.zeros(shape + (3,))
    closed = jnp.zeros(shape, bool)
    u, e, sign, v = u[:, None, :, None], e[:, None], sign[:, None], v[:, None, :, None]  # S and steps axes
    turn = turn[:, None, :, None]
    senses_scale = 1.0 / config.network.distance_scale
    made = dict(
        trail=Perturbation((s * after)[..., None] * u, zero1, zero3, closed),
        blip=Perturbation((s * at)[..., None] * u, zero1, zero3, closed),
        noise=Perturbation((s * after)[..., None] * e, zero1, zero3, closed),
        heading=Perturbation(zero2, s / config.vehicle.radius * after * sign, zero3, closed),
        open_loop=Perturbation(zero2, s / config.vehicle.radius * after * turn, zero3,
                               jnp.broadcast_to((t[None, :] > times[:, None])[:, None, None, :], shape)),
        senses=Perturbation(zero2, zero1, (s * senses_scale * at)[..., None] * v, closed),
    )
    return jax.tree.map(lambda *x: jnp.stack(x), *(made[g] for g in targets))


def _merge(groups):
    """Adjacent (start, stop, flag) ranges with the same flag joined: [(0, 4, F), (4, 8, F), (8, 12, T)] ->
    [(0, 8, F), (8, 12, T)]."""
    out = []
    for lo, hi, flag in groups:
        if out and out[-1][2] == flag and out[-1][1] == lo:
            out[-1] = (out[-1][0], hi, flag)
        else:
            out.append((lo, hi, flag))
    return out


@functools.partial(jax.jit, static_argnames=("config", "steps", "repeats", "targets"))
def _batch(genomes_a, genomes_b, keys, times, strengths, threshold, settle, config, steps: int, repeats: int,
           targets: tuple):
    """perturbation_batch's device work for pairs [P, D]: every reduced number, per pair."""

    def one(genome_a, genome_b, key):
        weights, weights_a = game.pair_weights(genome_a, genome_b, config), network.unflatten(genome_a, config.network)
        agents, turn, f1, f2 = live_game(weights, no_perturbation(steps), config)
        recorded_b = vehicle.VehicleState(*(x[:, 1] for x in agents))
        ref = jnp.stack([agents.x[:, 0], agents.y[:, 0]], -1)  # A's trail, live = against the recording
        a0, _, _ = virtual_game(weights_a, recorded_b, (f1, f2), no_perturbation(steps), config)
        replay = jnp.max(jnp.abs(jnp.stack([a0.x, a0.y], -1) - ref))
        p = perturbations(key, targets, times, strengths, repeats, steps, config)
        lead = p.offset.shape[:4]  # [G, T, S, R]
        flat = jax.tree.map(lambda x: x.reshape(-1, *x.shape[4:]), p)
        live_agents, live_turn, _, _ = jax.vmap(lambda q: live_game(weights, q, config))(flat)
        # against the recording; only the open_loop target's games carry the re-simulated B
        per = int(np.prod(lead[1:]))
        groups = [(i * per, (i + 1) * per, g == "open_loop") for i, g in enumerate(targets)]
        virtual_a, virtual_turn = jax.tree.map(lambda *x: jnp.concatenate(x), *(
            jax.vmap(lambda q: virtual_game(weights_a, recorded_b, (f1, f2), q, config, resimulate)[:2])(
                jax.tree.map(lambda x: x[lo:hi], flat))
            for lo, hi, resimulate in _merge(groups)))
        t = jnp.arange(steps)
        t0 = jnp.broadcast_to(times[None, :, None, None], lead).reshape(-1)
        window = t[None, :] > (t0 + settle)[:, None]  # [C, steps]
        switches = lambda ta, tb: jax.vmap(lambda a, b: fitness.role_switches(a, b, config.game.min_turn_hold)[0])(
            ta & window, tb & window)

        def reduce(x, y, turn_a, turn_b):
            departure = jnp.sqrt((x - ref[None, :, 0]) ** 2 + (y - ref[None, :, 1]) ** 2)  # [C, steps]
            crossed = (departure > threshold) & (t[None, :] >= t0[:, None])
            first = jnp.where(crossed.any(-1), jnp.argmax(crossed, -1) - t0, -1)
            after = t[None, :] >= t0[:, None]
            at = jnp.stack(
                [
                    jnp.where(((departure > d) & after).any(-1), jnp.argmax((departure > d) & after, -1) - t0, -1)
                    for d in DIVERGENCE_THRESHOLDS
                ],
                -1,
            )  # [C, thresholds]
            numbers = dict(time_to_divergence=first, time_to_divergence_at=at, final_departure=departure[:, -1],
                           max_departure=departure.max(-1), switches=switches(turn_a, turn_b))
            numbers = {k: v.reshape(*lead, *v.shape[1:]) for k, v in numbers.items()}
            curve = jnp.median(departure.reshape(*lead, steps)[:, 0], axis=2)  # at times[0]: [G, S, steps]
            return numbers, curve

        live, live_curve = reduce(live_agents.x[..., 0], live_agents.y[..., 0], live_turn[..., 0], live_turn[..., 1])
        virtual, virtual_curve = reduce(virtual_a.x, virtual_a.y, virtual_turn[..., 0], virtual_turn[..., 1])
        base_window = t[None, :] > (times + settle)[:, None]  # [T, steps]
        base = jax.vmap(lambda w: fitness.role_switches(turn[:, 0] & w, turn[:, 1] & w,
                                                        config.game.min_turn_hold)[0])(base_window)
        return dict(live=live, virtual=virtual, live_curve=live_curve, virtual_curve=virtual_curve,
                    unperturbed_switches=base, replay_max_deviation=replay, trail_a=ref,
                    trail_b=jnp.stack([recorded_b.x, recorded_b.y], -1))

    return jax.vmap(one)(genomes_a, genomes_b, keys)


def perturbation_batch(genomes_a, genomes_b, config, steps: int, times, strengths, repeats: int, seed: int = 0,
                       targets=TARGETS, threshold: float = THRESHOLD, settle: int = SETTLE,
                       recover_fraction: float = RECOVER_FRACTION, chunk: int = 8, pair_ids=None) -> dict:
    """Section 4.3 over many pairs [N, D] at once: every target (TARGETS, module docstring) x perturbation time
    t0 (`times`) x strength (distance units) x repeat (random directions), each against the live B and against
    B's recording. Per case (arrays [N, targets, times, strengths, repeats] under "live" and "virtual"):
    - departure(t): distance of A from its trail against the unperturbed recording (= its live trail; the
      replay is exact, `replay_max_deviation` [N] says by how much it is not);
    - time_to_divergence: steps from t0 to the first step t >= t0 with departure > `threshold` (default 20
      units: two steps' top travel, twice the largest perturbation of the issue (10), a fifth of the rear
      scope's reach: A has to have amplified the perturbation, not just followed a B displaced by up to 10),
      nan when it never does; time_to_divergence_at [..., len(DIVERGENCE_THRESHOLDS)] the same at departures of
      5, 20 and 50 units; final_departure (at the last step) and max_departure;
    - switches: role switches (fitness.role_switches, min_turn_hold) over the steps t > t0 + `settle`;
    - recovered: switches >= required, required = max(MIN_BASE_SWITCHES, ceil(recover_fraction x the
      unperturbed game's switches over the same steps)), i.e. at least half the turn exchanges that A and B
      had there go on; defined only where the unperturbed game has >= MIN_BASE_SWITCHES (2: one exchange
      there and back) switches after t0 + settle (`assessable` [N, times]; elsewhere recovered is False, and
      the summary leaves the case out).
    Also the median departure over repeats at t0 = times[0] (put the paper's 340 first) for the paper's
    figure, curves[partner] [N, targets, strengths, steps], and each pair's unperturbed trails [N, steps, 2].
    The random vectors are those of pair id `pair_ids[i]` (default 0 for every pair: the same directions and
    noise for every pair); pairs go to the device `chunk` at a time (the last chunk padded), so results do not
    depend on `chunk`. Memory per chunk ~ chunk x cases x steps x 60 bytes."""
    targets = tuple(targets)
    unknown = [t for t in targets if t not in TARGETS]
    if unknown or not targets:
        raise ValueError(f"targets must be among {TARGETS}, got {targets!r}")
    times, strengths = [int(t) for t in times], [float(s) for s in strengths]
    if not times or not strengths or min(times) < 0 or max(times) >= steps:
        raise ValueError(f"times must be steps of the game [0, {steps}), got {times}")
    genomes_a, genomes_b = np.asarray(genomes_a, np.float32), np.asarray(genomes_b, np.float32)
    n = len(genomes_a)
    ids = np.zeros(n, np.int64) if pair_ids is None else np.asarray(pair_ids, np.int64)
    base = jax.random.PRNGKey(seed)
    keys = np.asarray(jax.vmap(lambda i: jax.random.fold_in(base, i))(jnp.asarray(ids, jnp.uint32)))
    parts = []
    for start in range(0, n, chunk):
        idx = np.arange(start, start + chunk).clip(max=n - 1)  # the last chunk padded with its last pair
        out = _batch(genomes_a[idx], genomes_b[idx], keys[idx], jnp.asarray(times), jnp.asarray(strengths),
                     jnp.float32(threshold), jnp.int32(settle), config, steps, repeats, targets)
        parts.append(jax.tree.map(lambda x: np.asarray(x)[: min(chunk, n - start)], out))
    out = jax.tree.map(lambda *x: np.concatenate(x), *parts)
    base_switches = out["unperturbed_switches"]  # [N, T]
    required = np.maximum(MIN_BASE_SWITCHES, np.ceil(recover_fraction * base_switches))
    assessable = base_switches >= MIN_BASE_SWITCHES
    result = dict(
        targets=list(targets),
        times=times,
        divergence_thresholds=list(DIVERGENCE_THRESHOLDS),
        strengths=strengths,
        repeats=repeats,
        steps=steps,
        threshold=float(threshold),
        settle=int(settle),
        recover_fraction=float(recover_fraction),
        unperturbed_switches=base_switches,
        required_switches=required,
        assessable=assessable,
        replay_max_deviation=out["replay_max_deviation"],
        curve_time=times[0],
        curves={k: out[f"{k}_curve"] for k in PARTNERS},
        trail_a=out["trail_a"],
        trail_b=out["trail_b"],
    )
    for k in PARTNERS:
        numbers = dict(out[k])
        for name in ("time_to_divergence", "time_to_divergence_at"):
            ttd = numbers[name].astype(float)
            numbers[name] = np.where(ttd < 0, np.nan, ttd)
        numbers["recovered"] = (numbers["switches"] >= required[:, None, :, None, None]) & assessable[
            :, None, :, None, None
        ]
        result[k] = numbers
    return result


def perturbation_study(genome_a, genome_b, config, steps: int, times, strengths, repeats: int, seed: int = 0,
                       target="trail", threshold: float = THRESHOLD, settle: int = SETTLE,
                       recover_fraction: float = RECOVER_FRACTION) -> dict:
    """Section 4.3 for one pair (genomes [D]): perturbation_batch of the pair alone (pair id 0), its result
    with the pair axis (length 1) kept. `target`: one of TARGETS, or several (a sequence or a comma list).
    Strengths are distance units, but with "senses" the only target sizes of the kick on A's inputs, as they
    always were (module docstring): the batch gets size x d0, whose kick (s / d0) v is size v, and
    the result's `strengths` are the sizes as given (`strength_unit` says which)."""
    targets = tuple(t.strip() for t in target.split(",")) if isinstance(target, str) else tuple(target)
    unknown = [t for t in targets if t not in TARGETS]
    if unknown or not targets:
        raise ConfigError(f"target must be among {', '.join(TARGETS)} (or a comma list of them), got {target!r}")
    kicks = targets == ("senses",)
    scale = config.network.distance_scale if kicks else 1.0
    result = perturbation_batch(np.asarray(genome_a)[None], np.asarray(genome_b)[None], config, steps, times,
                                [float(s) * scale for s in strengths], repeats, seed, targets, threshold, settle,
                                recover_fraction, chunk=1)
    if kicks:
        result["strengths"] = [float(s) for s in strengths]
    result["strength_unit"] = "input kick" if kicks else "distance"
    return result


def from_rows(rows, score_key: str = "lambda_a_given_b_ft"):
    """(labels [N], scores [N]) from lyapunov.classify_pairs rows: each pair's label and its finite-time
    lambda_{A|B} (nan where a row has none)."""
    labels = np.asarray([r["label"] for r in rows])
    scores = np.asarray([np.nan if r.get(score_key) is None else float(r[score_key]) for r in rows])
    return labels, scores


def broken(result: dict, partner: str, target: str, time=None, strength_index: int = 0):
    """(broken [N], assessable [N]) of each pair at one target and strength: the pair breaks when turn-taking is
    not recovered in more than half of its assessable cases (random directions, and with time=None every t0
    pooled; a tie is not broken). A pair with no assessable case (too few unperturbed switches after
    t0 + settle) is not assessable and counts for neither side."""
    g = result["targets"].index(target)
    recovered = result[partner]["recovered"][:, g, :, strength_index, :]  # [N, T, R]
    ok = result["assessable"]  # [N, T]
    if time is not None:
        i = result["times"].index(time)
        recovered, ok = recovered[:, i : i + 1], ok[:, i : i + 1]
    cases = ok.sum(1) * recovered.shape[-1]
    failed = ((~recovered) & ok[:, :, None]).sum((1, 2))
    return failed > cases / 2, cases > 0


def break_summary(result: dict, labels, scores=None, confidence: float = 0.95, permutations: int = 2000,
                  seed: int = 0, groups=("regular", "chaotic")) -> list[dict]:
    """The fraction of each group's pairs (labels [N], e.g. from_rows) that break (`broken`), with its Wilson
    interval, per partner (live, virtual) x target x t0 (each, and "all" pooled) x strength; beside it each
    group's median time to divergence (per pair the median over its cases, never = inf; then the median over
    the group's pairs with a percentile-bootstrap interval), and how well `scores` [N] (finite-time
    lambda_{A|B}) predict breaking among the assessable pairs of the groups: the ROC AUC (P(score of a broken
    pair > score of an unbroken one), U / (n1 n0)) with its two-sided Mann-Whitney p-value (normal
    approximation, tie-corrected) and a permutation p-value."""
    from tt_jax.study import stats

    labels = np.asarray(labels)
    scores = np.full(len(labels), np.nan) if scores is None else np.asarray(scores, float)
    rows = []
    for partner in PARTNERS:
        for g, target in enumerate(result["targets"]):
            for time in [*result["times"], None]:
                times = slice(None) if time is None else slice(result["times"].index(time),
                                                               result["times"].index(time) + 1)
                for si, strength in enumerate(result["strengths"]):
                    brk, ok = broken(result, partner, target, time, si)
                    ttd = result[partner]["time_to_divergence"][:, g, times, si, :]
                    per_pair = np.median(np.where(np.isnan(ttd), np.inf, ttd).reshape(len(labels), -1), axis=1)
                    row = dict(partner=partner, target=target, time="all" if time is None else time,
                               strength=strength)
                    for name in groups:
                        mask = ok & (labels == name)
                        n, k = int(mask.sum()), int(brk[mask].sum())
                        low, high = stats.wilson_interval(k, n, confidence)
                        median, m_low, m_high = stats.bootstrap_median(per_pair[labels == name], confidence,
                                                                       seed=seed)
                        row[name] = dict(pairs=n, broken=k, fraction=k / n if n else float("nan"), ci=(low, high),
                                         median_time_to_divergence=median, median_ci=(m_low, m_high))
                    use = ok & np.isin(labels, groups) & np.isfinite(scores)
                    pos, neg = scores[use & brk], scores[use & ~brk]
                    row["auc"] = dict(broken=len(pos), unbroken=len(neg), auc=stats.auc(pos, neg),
                                      p_normal=stats.mann_whitney_p(pos, neg),
                                      p_permutation=stats.auc_permutation_p(pos, neg, permutations, seed)
                                      if permutations else None)
                    rows.append(row)
    return rows


def plot_batch(result: dict, pairs=0, title: str = ""):
    """The paper's figure for each target: distance of A's trail against the perturbed partner from its trail
    against the unperturbed recording, over time, virtual (solid) and live (dashed), one colour per strength,
    perturbed at t0 = curve_time. `pairs`: one pair's index, or several (the median of their median curves)."""
    idx = np.atleast_1d(pairs)
    targets = result["targets"]
    cols = min(3, len(targets))
    rows = -(-len(targets) // cols)
    fig, axes = figure(rows, cols, figsize=(4.6 * cols, 3.5 * rows), squeeze=False)
    steps = result["curves"]["virtual"].shape[-1]
    t = np.arange(steps)
    from matplotlib import colormaps

    colours = colormaps["viridis"](np.linspace(0, 0.9, len(result["strengths"])))
    for g, (target, ax) in enumerate(zip(targets, axes.flat)):
        for si, strength in enumerate(result["strengths"]):
            for partner, style in (("virtual", "-"), ("live", "--")):
                curve = np.median(result["curves"][partner][idx, g, si], axis=0)
                ax.plot(t, curve, style, color=colours[si], lw=0.9,
                        label=f"{strength:g}" if partner == "virtual" else None)
        ax.axvline(result["curve_time"], color="k", lw=0.5, ls=":")
        ax.axhline(result["threshold"], color="tab:red", lw=0.5, ls=":")
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.set_ylim(bottom=0)
        ax.set_title(target, fontsize=9)
        if g // cols == rows - 1 or g + cols >= len(targets):
            ax.set_xlabel("step")
        if g % cols == 0:
            ax.set_ylabel("distance between A's trails")
    fig.subplots_adjust(hspace=0.3, wspace=0.25)
    for ax in list(axes.flat)[len(targets):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=6, title="strength (solid: recorded B, dashed: live B)", title_fontsize=6)
    pairs_text = f"pair {idx[0]}" if len(idx) == 1 else f"median of {len(idx)} pairs"
    fig.suptitle(f"{title + ': ' if title else ''}perturbed at step {result['curve_time']}, {pairs_text}; "
                 f"red: divergence threshold {result['threshold']:g}", fontsize=9)
    return fig


def pair_summary(result: dict, pair: int = 0) -> list[dict]:
    """One pair's numbers per partner x target x t0 x strength: the share of its repeats that recover (None
    where the case is not assessable), whether it breaks (`broken`), the median time to divergence (None:
    most never diverge) and the median final departure."""
    rows = []
    for partner in PARTNERS:
        r = result[partner]
        for g, target in enumerate(result["targets"]):
            for i, time in enumerate(result["times"]):
                ok = bool(result["assessable"][pair, i])
                for si, strength in enumerate(result["strengths"]):
                    ttd = r["time_to_divergence"][pair, g, i, si]
                    median_ttd = np.median(np.where(np.isnan(ttd), np.inf, ttd))
                    rows.append(dict(partner=partner, target=target, time=time, strength=strength,
                                     recovered=float(r["recovered"][pair, g, i, si].mean()) if ok else None,
                                     broken=bool(broken(result, partner, target, time, si)[0][pair]) if ok else None,
                                     median_time_to_divergence=float(median_ttd) if np.isfinite(median_ttd) else None,
                                     median_final_departure=float(np.median(r["final_departure"][pair, g, i, si])),
                                     switches=r["switches"][pair, g, i, si].tolist()))
    return rows
