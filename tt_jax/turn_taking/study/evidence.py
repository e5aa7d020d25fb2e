"""The paper's section-4 claims, measured on every sampled generation's best pair of several seeds and pooled
with statistics. One row per pair (`measure_seed`), then `pool` over seeds:

- section 4.1, regular then chaotic: labels from the coupled Lyapunov exponent (`lyapunov.classify_pairs`), the
  order test (regular pairs earlier than chaotic ones: one-sided Mann-Whitney per seed, stratified over
  seeds), the label's sensitivity to its threshold and its agreement with switch-interval regularity (CV);
- section 4.1, noise: how far a pair's trail moves when the evolution's sensor noise is on, regular against
  chaotic; noise-induced turn-taking (`noise.noise_induced`) and whether small noise breaks the circle;
- section 4.2, prediction: skill against persistence and the constant guess (`prediction`), one agent early and
  both later, and the error near role switches only where both agents beat persistence;
- section 4.4, adaptability: a generation's agent against the partners of every other sampled generation
  (`coupling.coupling_matrix`), against its generation and regular against chaotic.
Section 4.3 (live against recorded partners) is measured by `tt_jax.turn_taking.analysis.virtual` and pooled here by
`pool_perturbations`.
"""

from __future__ import annotations

import functools
import math

import jax
import jax.numpy as jnp
import numpy as np
from scipy import stats as sps

from tt_jax.study import stats
from tt_jax.run.select import best_pairs
from tt_jax.study.common import figure
from tt_jax.turn_taking.analysis import coupling, lyapunov, noise, prediction, targets, trails

REGULAR_CV = 0.25  # switch intervals with a CV below this are "periodic" (the regularity the trails show)
PERMUTATIONS = 2000  # of each permutation p (Spearman's, the 4.3 AUCs'): its floor is 1 / 2,001, about 5e-4


# --- statistics the pooling needs beyond tt_jax.study.stats --------------------------------------------

def one_sided_mann_whitney(low, high) -> dict:
    """Do values of `low` tend to lie below those of `high`? U, the AUC P(high > low), and the one-sided p of the
    normal approximation (tie-corrected, continuity-corrected: scipy's mannwhitneyu, method "asymptotic"); p
    is nan if either group is empty."""
    low, high = np.asarray(low, float), np.asarray(high, float)
    if len(low) == 0 or len(high) == 0:
        return dict(n_low=len(low), n_high=len(high), auc=float("nan"), p=float("nan"))
    test = sps.mannwhitneyu(high, low, alternative="greater", method="asymptotic", use_continuity=True)
    return dict(n_low=len(low), n_high=len(high), auc=float(test.statistic) / (len(low) * len(high)),
                p=float(test.pvalue))


def stratified_mann_whitney(groups) -> dict:
    """The one-sided test of `one_sided_mann_whitney` pooled over strata (seeds) without mixing them: the sum of
    each stratum's U - E[U] over the square root of the sum of their variances (van Elteren's test with equal
    weights). `groups`: [(low, high), ...]; strata with an empty group are left out."""
    deviation = variance = 0.0
    used = 0
    for low, high in groups:
        low, high = np.asarray(low, float), np.asarray(high, float)
        if len(low) == 0 or len(high) == 0:
            continue
        mean, var = stats.u_moments(low, high)
        deviation += stats.mann_whitney_u(high, low) - mean
        variance += var
        used += 1
    if used == 0 or variance <= 0:
        return dict(strata=used, z=float("nan"), p=float("nan"))
    z = (deviation - 0.5) / math.sqrt(variance)
    return dict(strata=used, z=z, p=float(sps.norm.sf(z)))


def proportion(k: int, n: int) -> dict:
    low, high = stats.wilson_interval(int(k), int(n))
    return dict(k=int(k), n=int(n), fraction=(k / n if n else float("nan")), ci95=[low, high])


# --- measuring one seed ------------------------------------------------------------------------------------

def measure_seed(run, generations, steps: int = 1000, transient: int = 200, window=(340, 1000),
                 lambda_threshold: float = 0.01, noise_levels=(0.0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.15, 0.2, 0.3),
                 noise_repeats: int = 8, switch_window: int = 10, permutations: int = 200, seed: int = 0) -> list[dict]:
    """One row per generation, in increasing order whatever the order given (each pair's noise follows its place
    in the batch): the best pair's numbers for every claim (each analysis batched over all pairs)."""
    config = run.config
    generations = sorted(int(g) for g in generations)
    a, b = best_pairs(run, generations)
    min_switches = targets.MIN_SWITCHES
    rows = lyapunov.classify_pairs(a, b, config, steps, transient, min_switches, lambda_threshold, seed, window)

    sweep = noise.noise_sweep(a, b, config, list(noise_levels), noise_repeats, steps, seed)
    verdicts = noise.noise_induced(sweep, list(noise_levels), 0.1, min_switches)
    tp, sw, share = (np.mean(sweep[k], axis=-1) for k in ("turn_performance", "switches", "turn_share_a"))
    small = list(noise_levels).index(0.02) if 0.02 in noise_levels else None

    evolution_noise = config.game.sensor_noise
    t = trails.trails(a, b, config, steps, evolution_noise, seed)
    nf, noisy = t["noise_free"], t["noisy"]

    pred = prediction.prediction_at_switches(a, b, config, steps, switch_window, permutations, seed)["per_pair"]

    matrix = np.asarray(coupling.coupling_matrix(a, b, config, steps, 0.0, 1, seed)["turn_performance"])
    G = len(generations)
    off = ~np.eye(G, dtype=bool)

    for i, (g, row) in enumerate(zip(generations, rows)):
        row["generation"] = int(g)
        v = verdicts[i]
        row.update(noise_free_turn_taking=v["noise_free_turn_taking"], noise_induced=v["noise_induced"],
                   critical_noise=v["critical_noise"], noise_free_one_sided=v["noise_free_one_sided"])
        if small is not None:
            row["turn_taking_at_noise_0.02"] = bool(
                tp[i, small] >= 0.1 and targets.takes_turns(sw[i, small], share[i, small], min_switches)
            )
        row["trail_centre_shift"] = trails.centre_shift(nf, noisy, i)
        row["trail_median_distance_a"] = float(np.median(np.linalg.norm(nf["a"][i] - noisy["a"][i], axis=-1)))
        row["noisy_switches"] = float(noisy["switches"][i])
        p = pred[i]
        row.update(skill_a=p["skill_a"]["persistence"]["all"], skill_b=p["skill_b"]["persistence"]["all"],
                   skill_const_a=p["skill_a"]["constant"]["all"], skill_const_b=p["skill_b"]["constant"]["all"],
                   predicts=p["predicts"], switch_ratio=p["ratio"],
                   persistence_switch_ratio=(p.get("persistence") or {}).get("ratio"))
        row["adaptability_a"] = float(matrix[i][off[i]].mean()) if G > 1 else float("nan")  # A_g with other B
        row["adaptability_b"] = float(matrix[:, i][off[:, i]].mean()) if G > 1 else float("nan")
    return rows



# --- what the claims need beyond measure_seed's rows ------------------------------------------------------------

ROUNDING_EPSILON = 1e-6  # radians added to a start heading: a last-bit-sized change (float32 spacing at pi/2: 1.2e-7)
ROUNDING_DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1))  # +-epsilon on A's start heading, then on B's


def rounding_labels(a, b, config, steps: int, transient: int, lambda_threshold: float, seed: int = 0,
                    epsilon: float = ROUNDING_EPSILON) -> list[list[str]]:
    """Per pair, the label (no turn-taking / regular / chaotic, as `lyapunov.label`) of each rounding-level replay:
    the noise-free game and the coupled lambda with one start heading moved by +-epsilon (ROUNDING_DIRECTIONS),
    all in one compiled call (`_rounding_replays`)."""
    offsets = jnp.asarray(ROUNDING_DIRECTIONS, jnp.float32) * epsilon
    keys = jax.random.split(jax.random.PRNGKey(seed), len(a))
    lam, switches, share = (np.asarray(x) for x in _rounding_replays(jnp.asarray(a), jnp.asarray(b), keys, offsets,
                                                                      config, steps, transient))
    return [[lyapunov.label(float(switches[i, k]), float(lam[i, k]), targets.MIN_SWITCHES, lambda_threshold,
                            float(share[i, k])) for k in range(len(ROUNDING_DIRECTIONS))] for i in range(len(a))]


@functools.partial(jax.jit, static_argnames=("config", "steps", "transient"))
def _rounding_replays(genomes_a, genomes_b, keys, offsets, config, steps: int, transient: int):
    """[pairs, offsets] of (coupled lambda, role switches, A's turn share) of the noise-free game started with the
    headings moved by offsets [K, 2] (the inputs recomputed from the moved start)."""
    from tt_jax.turn_taking.model import fitness, game, sensors

    zero = jnp.zeros((2, 3))
    base = game.initial_game_state(config)

    def one(genome_a, genome_b, key, offset):
        agents = base.agents._replace(theta=base.agents.theta + offset)
        start = base._replace(agents=agents, inputs=sensors.observe(agents, config.network, config.game).inputs)
        weights = game.pair_weights(genome_a, genome_b, config)
        lam = lyapunov.largest_lyapunov(lambda s: game.step(weights, s, zero, config)[0], start, steps, key,
                                        transient)[0]
        _, trace = game.run(genome_a, genome_b, start, jnp.zeros((steps, 2, 3)), config)
        switches = fitness.role_switches(trace.turn_a, trace.turn_b, config.game.min_turn_hold)[0]
        held_a, held_b = jnp.sum(trace.turn_a, dtype=jnp.float32), jnp.sum(trace.turn_b, dtype=jnp.float32)
        share = jnp.where(held_a + held_b > 0, held_a / jnp.maximum(held_a + held_b, 1.0), 0.5)
        return lam, switches, share

    over_offsets = jax.vmap(one, in_axes=(None, None, None, 0))
    return jax.vmap(over_offsets, in_axes=(0, 0, 0, None))(genomes_a, genomes_b, keys, offsets)


def majority_label(original: str, perturbed) -> str:
    """The label most of the original and its rounding-level replays give (ties: the original's)."""
    votes = [original, *perturbed]
    counts = {k: votes.count(k) for k in votes}
    best = max(counts.values())
    return original if counts[original] == best else next(k for k in votes if counts[k] == best)


def measure_supplement(run, rows, steps: int = 1000, transient: int = 200, lambda_threshold: float = 0.01,
                       evolution_noise_repeats: int = 2, seed: int = 0) -> dict:
    """The claims' measures of one seed's sampled best pairs (rows from measure_seed):
    - per pair: the labels of the rounding-level replays and their majority; whether the noise-free game is a
      closed orbit (`periodicity.closed_orbit`) and its period;
    - the coupling matrices of section 4.4 as the paper means them: whether A_g and B_h *take turns*
      (`targets.takes_turns`, noise-free, and with the evolution's noise, the mean over
      `evolution_noise_repeats` noise seeds), their switches; and the genome distances |B_g - B_h| and
      |A_g - A_h| between the sampled generations' best agents."""
    from tt_jax.turn_taking.analysis import periodicity

    config = run.config
    generations = [r["generation"] for r in rows]
    a, b = best_pairs(run, generations)
    perturbed = rounding_labels(a, b, config, steps, transient, lambda_threshold, seed)
    t = trails.trails(a, b, config, steps, 0.0)["noise_free"]
    settle = min(periodicity.TRANSIENT, steps // 2)  # short games (tests) keep a window of half the game
    orbits = periodicity.closed_orbits(np.asarray(t["a"]), np.asarray(t["b"]), transient=settle,
                                       max_period=min(periodicity.MAX_PERIOD, (steps - settle) // 2))
    pairs = []
    for i, r in enumerate(rows):
        pairs.append(dict(generation=r["generation"], labels_rounding=perturbed[i],
                          label_majority=majority_label(r["label"], perturbed[i]),
                          closed_orbit=bool(orbits[i]["periodic"]), orbit_period=orbits[i]["period"],
                          orbit_return_distance=orbits[i]["return_distance"]))
    noise_free = coupling.coupling_matrix(a, b, config, steps, 0.0, 1, seed)
    noisy = coupling.coupling_matrix(a, b, config, steps, config.game.sensor_noise, evolution_noise_repeats, seed)
    tt = lambda m: targets.takes_turns(m["switches"], m["turn_share_a"]).astype(int)
    distance = lambda g: np.linalg.norm(g[:, None, :] - g[None, :, :], axis=-1).round(3)
    return dict(pairs=pairs, generations=generations,
                coupling=dict(turn_taking=tt(noise_free), switches=noise_free["switches"].round(2),
                              turn_performance=noise_free["turn_performance"].round(4),
                              turn_taking_noisy=tt(noisy), noisy_repeats=evolution_noise_repeats,
                              genome_distance_a=distance(np.asarray(a)), genome_distance_b=distance(np.asarray(b))))


PERTURBATION_TIMES = (340, 200, 500)  # the paper's 340 first (its curves are kept), and two other times
PERTURBATION_STRENGTHS = (0.1, 0.3, 1.0, 2.0, 5.0, 10.0)  # distance units: up to one step's top travel (10)
CURVE_EVERY = 10  # the departure curves are kept at every 10th step


def measure_perturbations(run, rows, steps: int = 1000, times=PERTURBATION_TIMES, strengths=PERTURBATION_STRENGTHS,
                          repeats: int = 4, seed: int = 0) -> dict:
    """Section 4.3 on every turn-taking pair of `rows` (measure_seed's): `virtual.perturbation_batch` over every
    target, time and strength, reduced to what the pooling needs per pair (recovered flags and times to
    divergence per case, as small integers) and to the median departure curve of each label."""
    from tt_jax.turn_taking.analysis import virtual

    chosen = [i for i, r in enumerate(rows) if r["label"] != "no turn-taking"]
    out = dict(targets=list(virtual.TARGETS), times=list(times), strengths=list(strengths), repeats=repeats,
               threshold=virtual.THRESHOLD, settle=virtual.SETTLE, generations=[rows[i]["generation"] for i in chosen],
               divergence_thresholds=list(virtual.DIVERGENCE_THRESHOLDS))
    if not chosen:
        return out
    a, b = best_pairs(run, [rows[i]["generation"] for i in chosen])
    result = virtual.perturbation_batch(a, b, run.config, steps, times, strengths, repeats, seed,
                                        pair_ids=[rows[i]["generation"] for i in chosen])
    out["assessable"] = result["assessable"].astype(int).tolist()
    for partner in virtual.PARTNERS:
        out[partner] = dict(
            recovered=result[partner]["recovered"].astype(int).tolist(),
            time_to_divergence=np.nan_to_num(result[partner]["time_to_divergence"], nan=-1).astype(int).tolist(),
            time_to_divergence_at=np.nan_to_num(result[partner]["time_to_divergence_at"], nan=-1).astype(int).tolist())
    labels = np.asarray([rows[i]["label"] for i in chosen])
    out["curves"] = {kind: {partner: np.median(result["curves"][partner][labels == kind], axis=0)[..., ::CURVE_EVERY]
                            .round(3).tolist() for partner in virtual.PARTNERS}
                     for kind in ("regular", "chaotic") if np.any(labels == kind)}
    out["replay_max_deviation"] = float(np.max(result["replay_max_deviation"]))
    return out


def pool_perturbations(seeds: dict[int, list[dict]], perturbations: dict[int, dict],
                       permutations: int = PERMUTATIONS) -> dict:
    """`virtual.break_summary` over the turn-taking pairs of every seed at once: the fraction of regular and of
    chaotic pairs that break, per partner x target x time x strength, with Wilson intervals, and the AUC of
    finite-time lambda_{A|B} for breaking."""
    from tt_jax.turn_taking.analysis import virtual

    first = next(iter(perturbations.values()))
    labels, scores, assessable = [], [], []
    numbers = {partner: dict(recovered=[], time_to_divergence=[]) for partner in virtual.PARTNERS}
    for s, p in perturbations.items():
        if "assessable" not in p:
            continue
        by_generation = {r["generation"]: r for r in seeds[s]}
        for i, g in enumerate(p["generations"]):
            labels.append(by_generation[g]["label"])
            score = by_generation[g].get("lambda_a_given_b_ft")
            scores.append(np.nan if score is None else score)
            assessable.append(p["assessable"][i])
            for partner in virtual.PARTNERS:
                numbers[partner]["recovered"].append(p[partner]["recovered"][i])
                numbers[partner]["time_to_divergence"].append(p[partner]["time_to_divergence"][i])
    if not labels:
        return dict(pairs=0)
    result = {k: first[k] for k in ("targets", "times", "strengths", "repeats")}
    result["assessable"] = np.asarray(assessable, bool)
    for partner in virtual.PARTNERS:
        ttd = np.asarray(numbers[partner]["time_to_divergence"], float)
        result[partner] = dict(recovered=np.asarray(numbers[partner]["recovered"], bool),
                               time_to_divergence=np.where(ttd < 0, np.nan, ttd))
    rows = virtual.break_summary(result, np.asarray(labels), np.asarray(scores), permutations=permutations)
    return dict(pairs=len(labels), regular=labels.count("regular"), chaotic=labels.count("chaotic"),
                assessable_pairs=int(np.any(result["assessable"], axis=1).sum()),
                threshold=first["threshold"], settle=first["settle"], rows=rows)


def plot_perturbation_curves(perturbations: dict[int, dict], kind: str):
    """The paper's figure pooled: the median over seeds of each seed's median departure curve of `kind` pairs,
    perturbed at the first time (340), per target; recorded B solid, live B dashed, one colour per strength."""
    from matplotlib import colormaps

    have = [p for p in perturbations.values() if kind in p.get("curves", {})]
    first = next(iter(perturbations.values()))
    targets, strengths = first["targets"], first["strengths"]
    fig, axes = figure(2, 3, figsize=(13, 6.5), squeeze=False)
    colours = colormaps["viridis"](np.linspace(0, 0.9, len(strengths)))
    for g, (target, ax) in enumerate(zip(targets, axes.flat)):
        for si, strength in enumerate(strengths):
            for partner, style in (("virtual", "-"), ("live", "--")):
                if not have:
                    continue
                curve = np.median([np.asarray(p["curves"][kind][partner])[g, si] for p in have], axis=0)
                ax.plot(np.arange(len(curve)) * CURVE_EVERY, curve, style, color=colours[si], lw=0.9,
                        label=f"{strength:g}" if partner == "virtual" else None)
        ax.axvline(first["times"][0], color="k", lw=0.5, ls=":")
        ax.axhline(first["threshold"], color="tab:red", lw=0.5, ls=":")
        ax.set_yscale("symlog", linthresh=1e-2)
        ax.set_ylim(bottom=0)  # distances: the symlog axis would otherwise show a negative half
        ax.set_title(target, fontsize=9)
        ax.set_xlabel("step", fontsize=8)
    axes.flat[0].set_ylabel("distance of A's trail from its unperturbed one", fontsize=8)
    fig.subplots_adjust(hspace=0.35)
    if have:
        axes.flat[0].legend(fontsize=6, title="strength (solid: recorded B, dashed: live B)", title_fontsize=6)
    fig.suptitle(f"{kind} pairs, perturbed at step {first['times'][0]}: median over {len(have)} seeds of each seed's "
                 f"median curve", fontsize=9)
    return fig


# --- pooling over seeds ------------------------------------------------------------------------------------

def pool(seeds: dict[int, list[dict]], lambda_threshold: float = 0.01,
         thresholds=(0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1)) -> dict:
    """Every claim's numbers per seed and pooled, with n, intervals and tests (see the module docstring). `seeds`
    in canonical order (tt_jax.study.common.canonical: seeds increasing, rows by generation), as
    tt-jax evidence reads and measures them."""
    every = [r for rows in seeds.values() for r in rows]
    turn_taking = _turn_taking(every)
    return dict(
        per_seed=_pool_per_seed(seeds),
        labels=_pool_labels(seeds, every, turn_taking),
        order=_pool_order(seeds),
        threshold_sweep=_pool_threshold_sweep(seeds, turn_taking, lambda_threshold, thresholds),
        order_by_cv=_pool_order_by_cv(seeds),
        area_by_label=_pool_area_by_label(seeds, turn_taking),
        cv_by_label=_pool_cv_by_label(turn_taking),
        noise_trails=_pool_noise_trails(seeds),
        noise_induced=_pool_noise_induced(seeds, every),
        prediction=_pool_prediction(seeds, turn_taking),
        adaptability=_pool_adaptability(seeds, every),
    )


def _with_label(rows, kind: str) -> list[dict]:
    return [r for r in rows if r["label"] == kind]


def _turn_taking(rows) -> list[dict]:
    return [r for r in rows if r["label"] != "no turn-taking"]


def _cv_periodic(r) -> bool:
    """The switch-interval label, the regularity the paper's trails show, to set beside the Lyapunov label."""
    return r["interval_cv"] is not None and not math.isnan(r["interval_cv"]) and r["interval_cv"] < REGULAR_CV


def _pool_per_seed(seeds) -> dict:
    """Section 4.1 within each seed: its label counts, its order test and the first generation of each label."""
    per_seed = {}
    for s, rows in seeds.items():
        reg, cha = _with_label(rows, "regular"), _with_label(rows, "chaotic")
        per_seed[s] = dict(
            pairs=len(rows), regular=len(reg), chaotic=len(cha), no_turn_taking=len(rows) - len(reg) - len(cha),
            order=one_sided_mann_whitney([r["generation"] for r in reg], [r["generation"] for r in cha]),
            first_regular=min((r["generation"] for r in reg), default=None),
            first_chaotic=min((r["generation"] for r in cha), default=None),
        )
    return per_seed


def _pool_labels(seeds, every, turn_taking) -> dict:
    """Section 4.1: how often the best pairs take turns, and how often that turn-taking is chaotic."""
    return dict(pairs=len(every), seeds=len(seeds),
                turn_taking=proportion(len(turn_taking), len(every)),
                chaotic_among_turn_taking=proportion(sum(r["label"] == "chaotic" for r in turn_taking),
                                                     len(turn_taking)))


def _pool_order(seeds) -> dict:
    """Section 4.1, regular then chaotic: the order test stratified over seeds."""
    return stratified_mann_whitney(
        [([r["generation"] for r in _with_label(rows, "regular")],
          [r["generation"] for r in _with_label(rows, "chaotic")])
         for rows in seeds.values()])


def _pool_threshold_sweep(seeds, turn_taking, lambda_threshold, thresholds) -> dict:
    """The label's threshold and its agreement with switch-interval regularity: whether the order of section 4.1
    rests on the one threshold chosen."""
    sweep = []
    for thr in thresholds:
        chaotic = [r["lyapunov"] > thr for r in turn_taking]
        agree = sum((not c) == _cv_periodic(r) for c, r in zip(chaotic, turn_taking))
        changed = sum((r["lyapunov"] > thr) != (r["lyapunov"] > lambda_threshold) for r in turn_taking)
        order = stratified_mann_whitney(
            [([r["generation"] for r in rows if r["label"] != "no turn-taking" and r["lyapunov"] <= thr],
              [r["generation"] for r in rows if r["label"] != "no turn-taking" and r["lyapunov"] > thr])
             for rows in seeds.values()])
        sweep.append(dict(threshold=thr, regular=len(chaotic) - sum(chaotic), chaotic=sum(chaotic),
                          changed_from_default=changed, agreement_with_cv=proportion(agree, len(turn_taking)),
                          order_p=order["p"], order_strata=order["strata"]))
    return dict(cv_periodic_below=REGULAR_CV, default=lambda_threshold, rows=sweep,
                cv_periodic=proportion(sum(_cv_periodic(r) for r in turn_taking), len(turn_taking)))


def _pool_order_by_cv(seeds) -> dict:
    """The order test of section 4.1 with the switch-interval label: periodic exchanges (CV < REGULAR_CV) against
    the rest, so that the order does not hang on the Lyapunov exponent alone."""
    periodic = lambda rows, yes: [r["generation"] for r in _turn_taking(rows) if _cv_periodic(r) == yes]
    return dict(
        per_seed={s: one_sided_mann_whitney(periodic(rows, True), periodic(rows, False)) for s, rows in seeds.items()},
        pooled=stratified_mann_whitney([(periodic(rows, True), periodic(rows, False)) for rows in seeds.values()]))


def _pool_area_by_label(seeds, turn_taking) -> dict:
    """What the paper's trails show: a regular pair stays on one patch, a chaotic one roams (area covered)."""
    area = lambda kind: [r["area"] for r in turn_taking if r["label"] == kind]
    return dict(
        measure="area of the rear-scope-sized grid cells either agent's noise-free trail visits",
        regular=_summary(area("regular")),
        chaotic=_summary(area("chaotic")),
        chaotic_roams_more=stratified_mann_whitney(
            [([r["area"] for r in _with_label(rows, "regular")], [r["area"] for r in _with_label(rows, "chaotic")])
             for rows in seeds.values()]),
        lambda_with_area=stats.spearman([r["lyapunov"] for r in turn_taking], [r["area"] for r in turn_taking],
                                        permutations=PERMUTATIONS),
        lambda_with_cv=stats.spearman(
            [r["lyapunov"] for r in turn_taking],
            [np.nan if r["interval_cv"] is None else r["interval_cv"] for r in turn_taking],
            permutations=PERMUTATIONS,
        ),
    )


def _pool_cv_by_label(turn_taking) -> dict:
    """How periodic each Lyapunov label's switch intervals are: the two labels' agreement seen from the CV."""
    cvs = lambda kind: [r["interval_cv"] for r in turn_taking if r["label"] == kind and r["interval_cv"] is not None
                        and not math.isnan(r["interval_cv"])]
    return {kind: dict(n=len(cvs(kind)), median=stats.median_or_nan(cvs(kind)),
                       periodic=proportion(sum(c < REGULAR_CV for c in cvs(kind)), len(cvs(kind))))
            for kind in ("regular", "chaotic")}


def _pool_noise_trails(seeds) -> dict:
    """Section 4.1, noise and trails: the chaotic pairs' trails move further with noise than the regular ones'."""
    shift = lambda rows, kind: [r["trail_centre_shift"] for r in _with_label(rows, kind)]
    return dict(
        measure="distance between the centres of the noise-free and the noisy game's trails (both agents)",
        regular=_summary([x for rows in seeds.values() for x in shift(rows, "regular")]),
        chaotic=_summary([x for rows in seeds.values() for x in shift(rows, "chaotic")]),
        chaotic_further=stratified_mann_whitney(
            [(shift(rows, "regular"), shift(rows, "chaotic")) for rows in seeds.values()]
        ),
    )


def _pool_noise_induced(seeds, every) -> dict:
    """Section 4.1, noise-induced turn-taking, and whether small noise (0.02) leaves the one-sided circle whole."""
    induced = [r for r in every if r["noise_induced"]]
    not_noise_free = [r for r in every if not r["noise_free_turn_taking"]]
    return dict(
        among_all=proportion(len(induced), len(every)),
        among_not_turn_taking_noise_free=proportion(len(induced), len(not_noise_free)),
        per_seed={s: sum(r["noise_induced"] for r in rows) for s, rows in seeds.items()},
        critical_noise=_summary([r["critical_noise"] for r in induced]),
        circle_holds_at_0_02=proportion(
            sum(not r.get("turn_taking_at_noise_0.02", False) for r in induced), len(induced)
        ),
    )


def _pool_prediction(seeds, turn_taking) -> dict:
    """Section 4.2: skill against persistence and the constant guess, one agent early and both later (each seed
    split at its own middle generation), and the error near role switches where both agents predict."""
    both = [r for r in turn_taking if r["predicts"]]
    early_late = []
    for rows in seeds.values():
        tt = _turn_taking(rows)
        if not tt:
            continue
        mid = (max(r["generation"] for r in rows) + 1) / 2
        early_late.append(([r for r in tt if r["generation"] < mid], [r for r in tt if r["generation"] >= mid]))
    gap = lambda rs: [abs(r["skill_a"] - r["skill_b"]) for r in rs]
    worse = lambda rs: [min(r["skill_a"], r["skill_b"]) for r in rs]
    return dict(
        skill_a=_summary([r["skill_a"] for r in turn_taking]),
        skill_b=_summary([r["skill_b"] for r in turn_taking]),
        skill_constant_a=_summary([r["skill_const_a"] for r in turn_taking]),
        skill_constant_b=_summary([r["skill_const_b"] for r in turn_taking]),
        both_beat_persistence=proportion(len(both), len(turn_taking)),
        one_beats_persistence=proportion(
            sum((r["skill_a"] > 0) != (r["skill_b"] > 0) for r in turn_taking), len(turn_taking)
        ),
        gap_smaller_late=stratified_mann_whitney([(gap(l), gap(e)) for e, l in early_late]),
        worse_agent_better_late=stratified_mann_whitney([(worse(e), worse(l)) for e, l in early_late]),
        switch_ratio_where_both_predict=dict(
            n=sum(r["switch_ratio"] is not None for r in both),
            agents=_summary([r["switch_ratio"] for r in both if r["switch_ratio"] is not None]),
            persistence=_summary(
                [r["persistence_switch_ratio"] for r in both if r["persistence_switch_ratio"] is not None]
            ),
        ),
    )


def _pool_adaptability(seeds, every) -> dict:
    """Section 4.4: adaptability against the generation (per seed, then the sign test over seeds) and regular
    against chaotic."""
    adapt = lambda r: (r["adaptability_a"] + r["adaptability_b"]) / 2
    # seeded by the run's seed: a seed's p does not change with which other seeds are pooled beside it
    with_generation = {s: stats.spearman([r["generation"] for r in rows], [adapt(r) for r in rows],
                                         permutations=PERMUTATIONS, seed=int(s))
                       for s, rows in seeds.items()}
    rhos = [v["rho"] for v in with_generation.values() if not math.isnan(v["rho"])]
    return dict(
        measure="mean noise-free tp of a generation's best agent with the best partners of every other sampled "
        "generation (mean of A's and B's)",
        with_generation=with_generation,
        chaotic_more_adaptable=stratified_mann_whitney(
            [([adapt(r) for r in _with_label(rows, "regular")], [adapt(r) for r in _with_label(rows, "chaotic")])
             for rows in seeds.values()]),
        regular=_summary([adapt(r) for r in _with_label(every, "regular")]),
        chaotic=_summary([adapt(r) for r in _with_label(every, "chaotic")]),
        seeds_rising=dict(positive=sum(r > 0 for r in rhos), seeds=len(rhos), sign_test_p=(
            stats.sign_p(sum(r > 0 for r in rhos), len(rhos)))),
    )


def _summary(values) -> dict:
    v = [float(x) for x in values if x is not None and not math.isnan(float(x))]
    if not v:
        return dict(n=0)
    median, low, high = stats.bootstrap_median(v)
    return dict(n=len(v), median=median, median_ci95=[low, high], q25=float(np.quantile(v, 0.25)),
                q75=float(np.quantile(v, 0.75)))

def plot_labels(seeds: dict[int, list[dict]]):
    """Labels over generations, one row per seed (the paper's regular-then-chaotic order)."""
    fig, ax = figure(figsize=(9, 0.45 * len(seeds) + 1.2))
    colours = {"regular": "tab:green", "chaotic": "tab:red", "no turn-taking": "0.8"}
    for y, (s, rows) in enumerate(sorted(seeds.items())):
        for kind, colour in colours.items():
            g = [r["generation"] for r in rows if r["label"] == kind]
            ax.plot(g, [y] * len(g), "s", ms=4, color=colour, label=kind if y == 0 else None)
    ax.set_yticks(range(len(seeds)), [f"seed {s}" for s in sorted(seeds)])
    ax.set_xlabel("generation")
    ax.legend(fontsize=7, ncol=3, loc="upper center", bbox_to_anchor=(0.5, 1.15))
    return fig


def plot_prediction(seeds: dict[int, list[dict]]):
    """Skill against persistence of both agents of the best pair over generations (clipped below at -3)."""
    fig, axes = figure(len(seeds), 1, figsize=(9, 1.3 * len(seeds) + 0.5), sharex=True, squeeze=False)
    for ax, (s, rows) in zip(axes[:, 0], sorted(seeds.items())):
        g = [r["generation"] for r in rows]
        ax.plot(g, np.maximum([r["skill_a"] for r in rows], -3), ".-", lw=0.6, ms=3, color="tab:red", label="A")
        ax.plot(g, np.maximum([r["skill_b"] for r in rows], -3), ".-", lw=0.6, ms=3, color="tab:blue", label="B")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_ylabel(f"seed {s}", fontsize=7)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("generation (skill against persistence, clipped at -3)")
    return fig
