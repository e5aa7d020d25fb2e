"""Paper section 4.2, prediction and role switching: each agent's prediction error step by step with the turn
segments under it, and a measured answer to the claim that prediction error rises sharply when the turn
switches: the mean error within `window` steps of a switch against the mean elsewhere, with a permutation
test (the same number of switch times placed at random).

Whether the agents predict at all is measured first: the skill 1 - MSE(agent) / MSE(baseline) of each agent's
three predictions against three reference forecasts of the same targets (the game's mean input, persistence
y(t+1) = y(t), linear extrapolation 2 y(t) - y(t-1)). A persistence forecast also fails at switches, so its
own ratio is reported beside the agents', and the agents' ratio means something only where their skill
against persistence is positive."""

from __future__ import annotations

import jax
import numpy as np

from tt_jax.study.common import figure
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.model import fitness


BASELINES = ("constant", "persistence", "linear")


def baseline_forecasts(targets) -> dict:
    """The reference forecasts of each step's target y(t+1), made from the targets themselves [..., T, 3]:
    constant (the game's mean input), persistence (y(t) for y(t+1)) and linear extrapolation (2 y(t) - y(t-1)).
    Steps 0 and 1 lack that history, so every forecast, the agent's included, is scored from step 2 (`scored`)."""
    targets = np.asarray(targets, np.float64)
    now, before = targets[..., 1:-1, :], targets[..., :-2, :]  # y(t) and y(t-1) for the targets of t = 2 .. T-1
    constant = np.broadcast_to(targets.mean(axis=-2, keepdims=True), now.shape)
    return dict(constant=constant, persistence=now, linear=2 * now - before)


def scored(series):
    """Steps 2 .. T-1 of a per-step series [..., T, 3]: those the baselines can forecast."""
    return np.asarray(series, np.float64)[..., 2:, :]


def skill(predictions, targets) -> dict:
    """Prediction skill 1 - MSE(agent) / MSE(baseline) against each baseline, per input neuron [..., 3] and over
    the three together ('all' [...]): 1 for a perfect predictor, 0 for one as good as the baseline, < 0 worse.
    Where the baseline never errs, -inf for an agent that does and nan where neither does (0 / 0: undefined, not
    the large number a floor under the baseline's error made of it). Also the mean squared errors themselves."""
    truth = scored(targets)
    mse = lambda forecast: np.mean((forecast - truth) ** 2, axis=-2)
    agent = mse(scored(predictions))
    out = dict(agent_mse=agent)
    for name, forecast in baseline_forecasts(targets).items():
        base = mse(forecast)
        out[name] = dict(per_neuron=1 - _ratio(agent, base), all=1 - _ratio(agent.sum(-1), base.sum(-1)), mse=base)
    return out


def wrap_error_share(predictions, targets, jump: float = 0.5) -> dict:
    """How much of the error falls at the bearing's wrap: the steps whose target bearing y₁(t+1) is more than
    `jump` from y₁(t) (y₁ = ½ + β/2π jumps by about 1 where β wraps; a change of half a turn in one step
    otherwise needs a partner passing within a few units). Per game [...]: the fraction of scored steps that
    wrap, and the share of the agent's and of persistence's squared error (three neurons summed) that falls on
    them (nan for an error that is 0 throughout: no error has a share)."""
    truth, now = scored(targets), baseline_forecasts(targets)["persistence"]
    wrap = np.abs(truth[..., 0] - now[..., 0]) > jump
    agent = np.sum((scored(predictions) - truth) ** 2, axis=-1)
    persist = np.sum((now - truth) ** 2, axis=-1)
    share = lambda e: _ratio(np.sum(e * wrap, axis=-1), np.sum(e, axis=-1))
    return dict(steps=wrap.mean(axis=-1), agent=share(agent), persistence=share(persist))


def persistence_error(targets) -> np.ndarray:
    """The per-step squared error of the persistence forecast summed over the three neurons, like P(t):
    [..., T] (steps 0 and 1 set to the mean of the rest, so that they weigh nothing in a switch ratio)."""
    truth = np.asarray(targets, np.float64)
    error = np.zeros(truth.shape[:-1])
    error[..., 1:] = np.sum((truth[..., 1:, :] - truth[..., :-1, :]) ** 2, axis=-1)
    error[..., :2] = error[..., 2:].mean(axis=-1, keepdims=True)
    return error


def prediction_at_switches(genomes_a, genomes_b, config, steps: int, window: int, permutations: int,
                           seed: int = 0) -> dict:
    """Noise-free games of the pairs [G, D]; per pair the skill of each agent against the baselines, and the
    error near switches vs elsewhere, the agents' and the persistence forecast's."""
    G = len(genomes_a)
    keys = jax.random.split(jax.random.PRNGKey(seed), G)
    trace = replay.play_pairs(genomes_a, genomes_b, keys, np.zeros(G, np.float32), config, steps, record=True)
    holder, switched, _ = jax.vmap(lambda a, b: fitness.turn_holder(a, b, config.game.min_turn_hold))(
        trace.turn_a, trace.turn_b)
    error = np.asarray(trace.prediction_error_a) + np.asarray(trace.prediction_error_b)
    rng = np.random.default_rng(seed)
    baseline = persistence_error(np.asarray(trace.inputs_a)) + persistence_error(np.asarray(trace.inputs_b))
    skills = {who: skill(np.asarray(getattr(trace, f"prediction_{who}")), np.asarray(getattr(trace, f"inputs_{who}")))
              for who in ("a", "b")}
    rows = []
    for i in range(G):
        at = np.flatnonzero(np.asarray(switched[i]))
        row = switch_window_ratio(error[i], at, window, permutations, rng)
        row["persistence"] = switch_window_ratio(baseline[i], at, window, permutations, rng)
        for who in ("a", "b"):
            row[f"skill_{who}"] = {name: dict(all=float(skills[who][name]["all"][i]),
                                              per_neuron=skills[who][name]["per_neuron"][i].tolist())
                                   for name in BASELINES}
            row[f"mse_{who}"] = skills[who]["agent_mse"][i].tolist()
        # both beat persistence; an undefined skill (nan: persistence never errs) beats nothing
        row["predicts"] = bool(row["skill_a"]["persistence"]["all"] > 0 and row["skill_b"]["persistence"]["all"] > 0)
        rows.append(row)
    return dict(
        per_pair=rows,
        error_a=np.asarray(trace.prediction_error_a),
        error_b=np.asarray(trace.prediction_error_b),
        baseline_error=baseline,
        holder=np.asarray(holder),
        turn_a=np.asarray(trace.turn_a),
        turn_b=np.asarray(trace.turn_b),
        switch_steps=[np.flatnonzero(np.asarray(s)) for s in switched],
    )


def _ratio(num, den):
    """num / den: inf where only den is 0, nan where both are (elementwise)."""
    num, den = np.asarray(num, float), np.asarray(den, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.where(num > 0, np.inf, np.nan))


def switch_window_ratio(error, at, window: int, permutations: int, rng) -> dict:
    """Mean of error [steps] within `window` steps of the switch steps `at`, over its mean elsewhere, and the
    one-sided permutation p-value of that ratio (switch times drawn at random, as many as there are; a draw
    whose windows cover every step, or whose ratio is 0 / 0, has no ratio and is left out of the null, the
    p-value counting the draws that have one: `permutations_used`). Where there is no ratio, `undefined` says
    why."""
    steps = len(error)
    row = dict(switches=int(len(at)), near=None, elsewhere=None, ratio=None, p_value=None, undefined=None)
    mask = _near(at, steps, window)
    if not len(at):
        return {**row, "undefined": "no role switch"}
    if mask.all():
        return {**row, "undefined": f"the steps within {window} of a switch are every step"}
    near, far = error[mask].mean(), error[~mask].mean()
    ratio = float(_ratio(near, far))
    if np.isnan(ratio):
        return {**row, "undefined": "the error is 0 near the switches and elsewhere"}
    null = np.full(permutations, np.nan)
    for k in range(permutations):
        m = _near(rng.choice(steps, size=len(at), replace=False), steps, window)
        if not m.all():
            null[k] = _ratio(error[m].mean(), error[~m].mean())
    null = null[~np.isnan(null)]
    row.update(near=near, elsewhere=far, ratio=ratio, p_value=(1 + np.sum(null >= ratio)) / (1 + len(null)),
               permutations_used=len(null))
    return row


def _near(at, steps: int, window: int) -> np.ndarray:
    mask = np.zeros(steps, bool)
    for s in at:
        mask[max(0, s - window): s + window + 1] = True
    return mask


def plot(result: dict, generations, window: int):
    G = len(generations)
    fig, axes = figure(G, 1, figsize=(11, 2.6 * G), squeeze=False)
    for i, (g, ax) in enumerate(zip(generations, axes[:, 0])):
        t = np.arange(result["error_a"].shape[1])
        top = max(result["error_a"][i].max(), result["error_b"][i].max(), 1e-6) * 1.05
        ax.fill_between(t, 0, top, where=result["turn_a"][i], color="tab:red", alpha=0.15, step="mid", lw=0,
                        label="A's turn")
        ax.fill_between(t, 0, top, where=result["turn_b"][i], color="tab:blue", alpha=0.15, step="mid", lw=0,
                        label="B's turn")
        ax.plot(t, result["error_a"][i], color="tab:red", lw=0.7, label="P_a(t)")
        ax.plot(t, result["error_b"][i], color="tab:blue", lw=0.7, label="P_b(t)")
        ax.plot(t, result["baseline_error"][i], color="0.4", lw=0.5, alpha=0.7, label="persistence, a + b")
        for s in result["switch_steps"][i]:
            ax.axvline(s, color="k", lw=0.5, ls="--")
        r = result["per_pair"][i]
        skills = (f"skill vs persistence A {r['skill_a']['persistence']['all']:.2f}, "
                  f"B {r['skill_b']['persistence']['all']:.2f}")
        if r["ratio"] is None:
            verdict = f"no switch ratio: {r['undefined']}"
        elif not r["predicts"]:
            verdict = "no switch ratio: an agent does not beat persistence"
        else:
            verdict = (
                f"error within {window} steps of a switch / elsewhere = {r['ratio']:.2f} (p = {r['p_value']:.3f};"
                f" persistence {r['persistence']['ratio']:.2f})"
            )
        ax.set_title(f"gen {g}: {r['switches']} switches; {skills}; {verdict}", fontsize=8)
        ax.set_ylim(0, top)
        ax.set_ylabel("prediction error")
    axes[0, 0].legend(fontsize=7, ncol=4, loc="upper right")
    axes[-1, 0].set_xlabel("step")
    return fig
