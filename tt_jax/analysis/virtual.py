"""Paper section 4.3, live against recorded interaction. Play A against B live and record B's trail; replay A
against the recording (a *virtual* B that moves as before but no longer reacts); then perturb at step t0, once
with the live B and once with the virtual B, and follow how far A's trail departs from the unperturbed one and
whether the turn-taking goes on. Two perturbations (`target`):
- "trail" (the paper's): B is displaced by a small random vector of the given length at t0 and goes on from
  there: the live B reacts to its new place, the recorded trail is shifted by the same vector from t0 on;
- "senses": a random vector of the given size is added to A's three inputs at t0 only.
Batched over perturbation times, strengths and random directions."""

from __future__ import annotations

import functools

import jax
import jax.numpy as jnp
import numpy as np

from tt_jax.analysis.common import figure
from tt_jax.model import fitness, game, network, sensors, vehicle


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


def against_recording(genome_a, recorded_b: vehicle.VehicleState, perturbation, config) -> game.Trace:
    """A (live) against B's recorded states after each step [steps]; A's inputs get `perturbation` [steps, 3]."""
    weights_a = network.unflatten(genome_a, config.network)

    def step(s: game.GameState, xs):
        b, kick = xs
        agents, view, out_a = recorded_partner_step(weights_a, game.agent(s.agents, 0), s.inputs[:, 0] + kick,
                                                    s.context[:, 0], b, config)
        record = game.Trace(
            turn_a=view.turn[0], turn_b=view.turn[1],
            prediction_error_a=game.prediction_error(out_a.prediction, view.inputs[:, 0]),
            prediction_error_b=jnp.zeros(()), a=game.agent(agents, 0), b=b)
        return game.GameState(agents, view.inputs, s.context.at[:, 0].set(out_a.context)), record

    return jax.lax.scan(step, game.initial_game_state(config), (recorded_b, perturbation))[1]


@functools.partial(jax.jit, static_argnames=("config", "steps"))
def _play(genome_a, genome_b, kicks, shifts, config, steps: int):
    """Live games with each kick [N, steps, 3] on A's inputs and shift [N, steps, 2] of B's position after a
    step, and A against B's unperturbed recording with the same kicks and the recording shifted likewise. The
    unperturbed games are row 0 of the same batches, so that before t0 every game is bitwise the same."""
    kicks = jnp.concatenate([jnp.zeros((1, steps, 3)), kicks])
    shifts = jnp.concatenate([jnp.zeros((1, steps, 2)), shifts])
    weights = game.pair_weights(genome_a, genome_b, config)

    def live_game(kick, shift):
        def step(s, xs):
            k, d = xs
            s, record = game.step(weights, s, jnp.stack([k, jnp.zeros(3)]), config, record=True)
            # B displaced after this step (d is 0 but at t0)
            agents = s.agents._replace(x=s.agents.x.at[1].add(d[0]), y=s.agents.y.at[1].add(d[1]))
            s = s._replace(agents=agents, inputs=sensors.observe(agents, config.network, config.game).inputs)
            return s, record._replace(b=game.agent(agents, 1))
        return jax.lax.scan(step, game.initial_game_state(config), (kick, shift))[1]

    live = jax.vmap(live_game)(kicks, shifts)
    recorded_b = jax.tree.map(lambda x: x[0], live.b)

    def virtual_game(kick, shift):
        offset = jnp.cumsum(shift, axis=0)  # the recording, shifted from t0 on
        b = recorded_b._replace(x=recorded_b.x + offset[:, 0], y=recorded_b.y + offset[:, 1])
        return against_recording(genome_a, b, kick, config)

    virtual = jax.vmap(virtual_game)(kicks, shifts)
    first, rest = (lambda t: jax.tree.map(lambda x: x[0], t)), (lambda t: jax.tree.map(lambda x: x[1:], t))
    return first(live), rest(live), rest(virtual), first(virtual)


def perturbation_study(genome_a, genome_b, config, steps: int, times, strengths, repeats: int, seed: int = 0,
                       target: str = "trail") -> dict:
    """strengths: distances B is displaced by (target "trail") or sizes of the kick on A's inputs ("senses")."""
    if target not in ("trail", "senses"):
        raise ValueError(f"target must be 'trail' or 'senses', got {target!r}")
    times, strengths = list(times), list(strengths)
    n = len(times) * len(strengths) * repeats
    idx = np.arange(n)
    t_of, s_of = np.asarray(times)[idx // (len(strengths) * repeats)], np.asarray(strengths)[(idx // repeats) % len(strengths)]
    kicks, shifts = np.zeros((n, steps, 3), np.float32), np.zeros((n, steps, 2), np.float32)
    key = jax.random.PRNGKey(seed)
    if target == "senses":
        kicks[idx, t_of] = np.asarray(jax.random.uniform(key, (n, 3), minval=-1.0, maxval=1.0)) * s_of[:, None]
    else:
        angle = np.asarray(jax.random.uniform(key, (n,), minval=-np.pi, maxval=np.pi))
        shifts[idx, t_of] = np.stack([np.cos(angle), np.sin(angle)], -1) * s_of[:, None]
    live0, live, virtual, virtual0 = _play(genome_a, genome_b, jnp.asarray(kicks), jnp.asarray(shifts), config, steps)
    pos = lambda s: np.stack([np.asarray(s.x), np.asarray(s.y)], -1)
    ref = pos(live0.a)
    dev_live = np.linalg.norm(pos(live.a) - ref, axis=-1)  # [n, steps]
    dev_virtual = np.linalg.norm(pos(virtual.a) - ref, axis=-1)
    base = _after(jax.tree.map(lambda x: np.broadcast_to(x, (n, *np.shape(x))), live0), t_of, config)
    live_after, virtual_after = _after(live, t_of, config), _after(virtual, t_of, config)
    recovered = lambda s: (s[1] >= 0.5 * base[1]) & (s[0] >= 0.5 * base[0])
    live_ok, virtual_ok = recovered(live_after), recovered(virtual_after)
    rows = [dict(time=int(t_of[k]), strength=float(s_of[k]),
                 live_turn_performance=live_after[0][k], live_switches=live_after[1][k],
                 virtual_turn_performance=virtual_after[0][k], virtual_switches=virtual_after[1][k],
                 unperturbed_turn_performance=base[0][k], unperturbed_switches=base[1][k],
                 live_recovers=bool(live_ok[k]), virtual_recovers=bool(virtual_ok[k]),
                 live_final_deviation=float(dev_live[k, -1]), virtual_final_deviation=float(dev_virtual[k, -1]))
            for k in range(n)]
    return dict(cases=rows, target=target, deviation_live=dev_live, deviation_virtual=dev_virtual,
                virtual_replay_max_deviation=float(np.max(np.linalg.norm(pos(virtual0.a) - ref, axis=-1))),
                trail_live=ref, trail_b=pos(live0.b))


def _after(trace, t0, config):
    """(turn performance, role switches) of each game [N] counted over the steps after its kick at t0 [N]."""
    steps = trace.turn_a.shape[-1]
    later = np.arange(steps)[None, :] > np.asarray(t0)[:, None]
    ta, tb = np.asarray(trace.turn_a) & later, np.asarray(trace.turn_b) & later
    switches, _ = jax.vmap(lambda a, b: fitness.role_switches(a, b, config.game.min_turn_hold))(ta, tb)
    remaining = later.sum(-1)
    tp = ta.sum(-1) * tb.sum(-1) / np.maximum(remaining / 2, 1) ** 2
    return tp.astype(float), np.asarray(switches, float)


def summary(result: dict) -> dict:
    cases = result["cases"]
    rate = lambda key: float(np.mean([c[key] for c in cases])) if cases else None
    return dict(cases=len(cases), live_recovery_rate=rate("live_recovers"), virtual_recovery_rate=rate("virtual_recovers"),
                live_switches_after=rate("live_switches"), virtual_switches_after=rate("virtual_switches"),
                unperturbed_switches_after=rate("unperturbed_switches"),
                virtual_replay_max_deviation=result["virtual_replay_max_deviation"])


def plot(result: dict, generation: int):
    fig, axes = figure(1, 2, figsize=(11, 4))
    t = np.arange(result["deviation_live"].shape[1])
    for dev, colour, label in ((result["deviation_live"], "tab:green", "live B"),
                               (result["deviation_virtual"], "tab:purple", "virtual (recorded) B")):
        axes[0].plot(t, np.median(dev, 0), color=colour, label=f"{label}: median")
        axes[0].fill_between(t, np.percentile(dev, 10, 0), np.percentile(dev, 90, 0), color=colour, alpha=0.2)
    axes[0].set_yscale("symlog", linthresh=1e-3)
    axes[0].set_xlabel("step")
    axes[0].set_ylabel("distance of A from its unperturbed trail")
    axes[0].legend(fontsize=7)
    s = summary(result)
    axes[0].set_title(f"gen {generation}: turn-taking recovers after the kick in {100 * s['live_recovery_rate']:.0f}% "
                      f"(live) vs {100 * s['virtual_recovery_rate']:.0f}% (virtual) of {s['cases']} cases", fontsize=8)
    axes[1].plot(*result["trail_live"].T, color="tab:red", lw=0.7, label="A (unperturbed)")
    axes[1].plot(*result["trail_b"].T, color="tab:blue", lw=0.7, label="B (recorded)")
    axes[1].set_aspect("equal", adjustable="datalim")
    axes[1].legend(fontsize=7)
    return fig
