"""What each analysis command reports of a run (`tt-jax trails`, `noise`, `prediction`, `virtual`, `coupling`,
`classify`, `evolution`): the analysis of the run's best pairs at the chosen generations, shaped into the numbers
its JSON holds, its figure and its one summary line. Each is a keyword-only function of the run and the command's
options; the command parses, calls and writes (tt_jax/cli/analysis.py)."""

from __future__ import annotations

import numpy as np

from tt_jax.config import ConfigError
from tt_jax.run import select
from tt_jax.run.archive import ArchiveError


def default_strengths(target: str) -> list[float]:
    """The live/virtual study's strengths where none are given: per lone target as the command always read them
    (the trail's in distance units, the senses' as input kicks), distances of 0.1 to 10 for several targets."""
    return {"trail": [0.1, 1.0, 5.0], "senses": [0.01, 0.03, 0.1]}.get(target, [0.1, 1.0, 10.0])


def trails(run, *, generations, noise, steps, seed) -> tuple[dict, object, str]:
    from tt_jax.turn_taking.analysis import trails as t

    gens = select.parse_generations(generations, run)
    noise = run.config.game.sensor_noise if noise is None else noise
    a, b = select.best_pairs(run, gens)
    result = t.trails(a, b, run.config, steps, noise, seed)
    numbers = dict(
        generations=gens,
        noise=noise,
        **{
            k: {
                s: result[k][s]
                for s in ("turn_performance", "switches", "turn_share_a", "mean_hold", "switch_steps", "a", "b")
            }
            for k in ("noise_free", "noisy")
        },
    )
    line = "; ".join(f"gen {g}: tp {result['noise_free']['turn_performance'][i]:.3f} noise-free "
                     f"({result['noise_free']['switches'][i]:.0f} switches), "
                     f"{result['noisy']['turn_performance'][i]:.3f} with noise {noise:g}" for i, g in enumerate(gens))
    return numbers, t.plot(result, gens), line



def noise(run, *, generations, levels, repeats, steps, seed, tp_threshold, min_switches) -> tuple[dict, object, str]:
    from tt_jax.turn_taking.analysis import noise as n

    gens = select.parse_generations(generations, run)
    levels = sorted(set([0.0] + list(levels)))
    a, b = select.best_pairs(run, gens)
    sweep = n.noise_sweep(a, b, run.config, levels, repeats, steps, seed)
    verdicts = n.noise_induced(sweep, levels, tp_threshold, min_switches)
    numbers = dict(generations=gens, levels=levels, repeats=repeats, tp_threshold=tp_threshold,
                   min_switches=min_switches, verdicts=verdicts,
                   mean_turn_performance=sweep["turn_performance"].mean(-1), mean_switches=sweep["switches"].mean(-1),
                   sd_turn_performance=sweep["turn_performance"].std(-1), games=int(sweep["switches"].size))
    induced = [g for g, v in zip(gens, verdicts) if v["noise_induced"]]
    line = (f"{sweep['switches'].size} games; noise-induced turn-taking at generations {induced} (critical noise "
            f"{[v['critical_noise'] for v in verdicts if v['noise_induced']]})" if induced
            else f"{sweep['switches'].size} games; no noise-induced turn-taking among generations {gens}")
    return numbers, n.plot(sweep, levels, gens, verdicts, run.config.game.sensor_noise), line



def prediction(run, *, generations, steps, window, permutations, seed) -> tuple[dict, object, str]:
    from tt_jax.turn_taking.analysis import prediction as p

    gens = select.parse_generations(generations, run)
    a, b = select.best_pairs(run, gens)
    result = p.prediction_at_switches(a, b, run.config, steps, window, permutations, seed)
    numbers = dict(generations=gens, window=window, permutations=permutations, per_pair=result["per_pair"],
                   switch_steps=[s.tolist() for s in result["switch_steps"]])
    pairs = result["per_pair"]
    skill = lambda who: np.median([r[f"skill_{who}"]["persistence"]["all"] for r in pairs])
    rows = [r for r in pairs if r["ratio"] is not None and r["predicts"]]
    own = [np.nan if r["persistence"]["ratio"] is None else r["persistence"]["ratio"] for r in rows]  # nan: 0 / 0
    line = (f"skill against persistence (median over {len(pairs)} pairs): A {skill('a'):.2f}, B {skill('b'):.2f}; "
            f"{sum(r['predicts'] for r in pairs)} pairs where both agents beat it; ")
    line += (f"on those with switches, error near switches / elsewhere: median ratio "
             f"{np.median([r['ratio'] for r in rows]):.2f} (persistence's own {np.median(own):.2f}), "
             f"{sum(r['p_value'] < 0.05 for r in rows)} of {len(rows)} significant at p < 0.05"
             if rows else "no switch ratio reported (it needs both agents to beat persistence, and switches)")
    return numbers, p.plot(result, gens[:6], window), line



def virtual(run, *, generations, times, steps, target, strengths, repeats, seed, threshold,
            settle) -> tuple[dict, object, str]:
    """The live/virtual study of the best pair of one generation (virtual.perturbation_study, i.e.
    perturbation_batch of that pair): every chosen target, strengths in distance units, but kick sizes on A's
    inputs with --target senses alone."""
    from tt_jax.turn_taking.analysis import virtual as v

    gens = select.parse_generations(generations, run)
    if len(gens) != 1:
        raise ArchiveError("--generations: the live/virtual study takes one generation")
    bad = [t for t in times if t >= steps]
    if bad:
        raise ConfigError(f"--times: step {bad[0]} is not before the game's end (--steps {steps})")
    a, b = select.best_pairs(run, gens)
    targets = list(v.TARGETS) if target == "all" else target.split(",")
    result = v.perturbation_study(a[0], b[0], run.config, steps, times, strengths, repeats,
                                  seed, targets, threshold=threshold, settle=settle)
    rows = v.pair_summary(result)
    rate = lambda partner: [r["recovered"] for r in rows if r["partner"] == partner and r["recovered"] is not None]
    live, virtual_ = rate("live"), rate("virtual")
    share = lambda rates: float(np.mean(rates)) if rates else None  # every row has --repeats cases
    replay = float(result["replay_max_deviation"][0])
    cases = len(targets) * len(times) * len(strengths) * repeats
    numbers = dict(generation=gens[0], times=times, strengths=strengths,
                   strength_unit=result["strength_unit"], repeats=repeats, targets=targets,
                   threshold=threshold, settle=settle,
                   summary=dict(cases=cases, assessable_cases=len(live) * repeats,
                                live_recovery_rate=share(live), virtual_recovery_rate=share(virtual_)),
                   unperturbed_switches=result["unperturbed_switches"][0], assessable=result["assessable"][0],
                   required_switches=result["required_switches"][0], virtual_replay_max_deviation=replay, cases=rows)
    what = (f"{cases} perturbations of the {targets[0]}" if len(targets) == 1 else
            f"{len(targets)} targets x {len(times)} times x {len(strengths)} strengths x "
            f"{repeats} repeats")
    line = (f"{what}: " + (f"turn-taking recovers in {100 * share(live):.0f}% with the live partner, "
                           f"{100 * share(virtual_):.0f}% with the recorded one"
                           if live else "no case to assess (too few role switches after t0 + settle)")
            + f" (replay matches live to {replay:.1e})")
    return numbers, v.plot_batch(result, 0, f"gen {gens[0]}"), line



def coupling(run, *, generations, generations_b, focus_a, focus_b, steps, noise, repeats, seed,
             progress=None) -> tuple[dict, object, str]:
    from tt_jax.turn_taking.analysis import coupling as c

    ga = select.parse_generations(generations, run)
    gb = select.parse_generations(generations_b or generations, run)
    focus_a = ga[-1] if focus_a is None else focus_a
    focus_b = gb[-1] if focus_b is None else focus_b
    if focus_a not in ga or focus_b not in gb:
        raise ArchiveError(f"--focus-a/--focus-b must be among the chosen generations (A: {ga[0]}..{ga[-1]}, "
                           f"B: {gb[0]}..{gb[-1]})")
    best_a, _ = select.best_pairs(run, ga)
    _, best_b = select.best_pairs(run, gb)
    result = c.coupling_matrix(best_a, best_b, run.config, steps, noise, repeats, seed,
                               progress=progress)
    numbers = dict(generations_a=ga, generations_b=gb, noise=noise, repeats=repeats, **result)
    diag = np.diag(result["turn_performance"]) if ga == gb else None
    line = (
        f"{result['games']} games ({len(ga)} x {len(gb)} generations); mean tp {result['turn_performance'].mean():.3f}"
        + (f", own pairs {diag.mean():.3f}" if diag is not None else "")
    )
    return numbers, c.plot(result, ga, gb, focus_a, focus_b), line



def classify(run, *, finite_time, steps, generations, transient, min_switches, lambda_threshold,
             seed) -> tuple[dict, object, str]:
    from tt_jax.turn_taking.analysis import lyapunov as ly

    # --finite-time A-B: steps [A, B) of the game; the default 340-1000 only where the game is that long
    text = finite_time or "340-1000"
    start, _, end = text.partition("-")
    if not (start.isdigit() and end.isdigit() and int(start) < int(end)):
        raise ConfigError(f"--finite-time: expected steps A-B with A < B, like 340-1000, got {text!r}")
    window = (int(start), int(end))
    if window[1] > steps:
        if finite_time is not None:
            raise ConfigError(f"--finite-time: the window {text} does not fit inside the game (--steps {steps})")
        window = None
    gens = select.parse_generations(generations, run)
    a, b = select.best_pairs(run, gens)
    rows = ly.classify_pairs(a, b, run.config, steps, transient, min_switches, lambda_threshold,
                             seed, window)
    for g, r in zip(gens, rows):
        r["generation"] = g
    counts = {k: sum(r["label"] == k for r in rows) for k in ("regular", "chaotic", "no turn-taking")}
    numbers = dict(generations=gens, transient=transient, min_switches=min_switches,
                   lambda_threshold=lambda_threshold, finite_time=window, counts=counts, pairs=rows)
    median = lambda suffix: ", ".join(f"{name} {np.median([r[key + suffix] for r in rows]):.2g}" for key, name in (
        ("lyapunov", "coupled"), ("lambda_a_given_b", "A|B"), ("lambda_b_given_a", "B|A")))
    line = (f"{len(rows)} generations: " + ", ".join(f"{v} {k}" for k, v in counts.items())
            + f"; median exponent per step: {median('')}"
            + (f" (steps {window[0]}-{window[1]}: {median('_ft')})" if window else
               f" (no finite-time window: the default 340-1000 is longer than --steps {steps})"))
    return numbers, ly.plot(gens, rows, lambda_threshold), line



def evolution(run, *, generations, steps) -> tuple[dict, object, str]:
    from tt_jax.turn_taking.analysis import evolution as e
    from tt_jax.turn_taking.analysis import trails as t

    gens = select.parse_generations(generations, run)
    a, b = select.best_pairs(run, gens)
    result = t.trails(a, b, run.config, steps, 0.0)
    numbers = dict(generations=gens, turn_performance=result["noise_free"]["turn_performance"],
                   switches=result["noise_free"]["switches"])
    history = run.history()
    return numbers, (e.plot_fitness(history), e.plot_trail_grid(result, gens)), \
        f"fitness of {len(history['generation'])} generations; trails of generations {gens}"
