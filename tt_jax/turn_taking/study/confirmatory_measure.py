"""What the confirmatory study measures on one seed (docs/preregistration.md), every option from the plan:

- the dense sample (best pair of every `dense_step`-th generation): the coupled Lyapunov exponent, role
  switches and turn share of the original replay and of the four rounding-level replays, from which the
  analysis labels each pair at every threshold (`labels_at`);
- the base sample (every `base_step`-th generation): evidence.measure_seed's rows, the supplement's closed orbits
  and coupling matrices, section 4.3 at the plan's strength, and same-generation unselected pairings;
- the matched pairs (turn-taking dense pairs in windows matched at any threshold): the outcomes the label rows
  compare (trail shift with noise, breaking, adaptability against the base partners, chasing in the window);
- the history measures (metrics.jsonl): turn-taking in the last generations, when it was established.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np
from tqdm import tqdm

from tt_jax.turn_taking.study import windows
from tt_jax.run.select import best_pairs
from tt_jax.turn_taking.analysis import lyapunov, targets, trails
from tt_jax.turn_taking.study import claims, evidence
from tt_jax.turn_taking.batch import replay

BATCH = 250  # dense pairs per compiled call: one shape for every seed
GAMES = 2048  # games per compiled call of `takes_turns_in`: one shape whatever the number of pairings
BUCKET = 64  # the matched pairs' batches are padded to a multiple of this: few compiled shapes over many seeds


def padded(generations: list[int]) -> list[int]:
    """The list repeated at its last entry up to a multiple of BUCKET (callers drop the copies)."""
    return list(generations) + [generations[-1]] * (-len(generations) % BUCKET)


def takes_turns_in(genomes_a, genomes_b, config, steps: int, amplitude: float = 0.0, repeats: int = 1,
                   seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Whether each pairing (rows of genomes_a, genomes_b [N, D]) takes turns, from the mean switches and turn
    share of `repeats` games (noise of `amplitude`), and those mean switches; calls of GAMES games, the last
    padded, so that pairings of any number share one compiled program."""
    n = len(genomes_a) * repeats
    pair, rep = np.arange(n) // repeats, np.arange(n) % repeats
    keys = np.asarray(jax.random.split(jax.random.PRNGKey(seed), repeats))[rep]
    stats = replay.statistics(np.asarray(genomes_a)[pair], np.asarray(genomes_b)[pair], keys, amplitude, config,
                              steps, GAMES)
    switches, share = (x.reshape(-1, repeats).mean(1) for x in (stats.switches, stats.turn_share_a))
    return targets.takes_turns(switches, share), switches


def dense_replays(run, generations, plan: dict) -> dict:
    """{generation: dict(lam, switches, share)}, each a list over the original and the rounding-level replays."""
    s, lab = plan["sampling"], plan["labels"]
    offsets = jnp.asarray([[0, 0], *lab["rounding_directions"]], jnp.float32) * lab["rounding_epsilon"]
    out = {}
    gens = list(generations)
    for start in range(0, len(gens), BATCH):
        chunk = gens[start:start + BATCH]
        filled = chunk + [chunk[-1]] * (BATCH - len(chunk))  # same shape, no recompilation
        a, b = best_pairs(run, filled)
        keys = jax.random.split(jax.random.PRNGKey(run.seed), len(gens) + BATCH)[start:start + BATCH]
        lam, switches, share = (np.asarray(x) for x in evidence._rounding_replays(
            jnp.asarray(a), jnp.asarray(b), keys, offsets, run.config, s["steps"], s["transient"]))
        for i, g in enumerate(chunk):
            out[int(g)] = dict(lam=lam[i].round(6).tolist(), switches=switches[i].tolist(),
                               share=share[i].round(6).tolist())
    return out


def label_of(entry: dict, threshold: float, plan: dict) -> str:
    """The majority label (over the original and its rounding-level replays) at `threshold`."""
    votes = [lyapunov.label(sw, lam, plan["labels"]["min_switches"], threshold, share)
             for lam, sw, share in zip(entry["lam"], entry["switches"], entry["share"])]
    return evidence.majority_label(votes[0], votes[1:])


def labels_at(dense: dict, threshold: float, plan: dict) -> dict:
    return {int(g): label_of(e, threshold, plan) for g, e in dense.items()}


def matched_generations(dense: dict, plan: dict) -> list[int]:
    """Turn-taking dense pairs in windows matched at any of the plan's thresholds: the pairs whose outcomes the
    label rows compare."""
    width = plan["sampling"]["window"]
    chosen = set()
    for threshold in plan["labels"]["thresholds"]:
        labels = labels_at(dense, threshold, plan)
        gens = sorted(labels)
        matched = windows.matched_windows(gens, [labels[g] for g in gens], width)
        chosen |= {g for g in gens if labels[g] in claims.TT and windows.window_of(g, width) in matched}
    return sorted(chosen)


def history_measures(run, plan: dict) -> dict:
    """Turn-taking in the evolution's own noisy games, from metrics.jsonl."""
    m = plan["measures"]
    h = run.history()
    last = slice(-m["evolves_last"], None)
    evolves = float(np.mean(targets.takes_turns(h["pair_switches"][last], h["pair_turn_share_a"][last])))
    w = m["established_window"]
    tp = np.asarray(h["pair_turn_performance"], float)
    running = np.convolve(tp, np.ones(w) / w, mode="valid") if len(tp) >= w else np.array([])
    reached = np.flatnonzero(running >= 0.5)
    return dict(evolves_fraction=evolves, established_generation=int(reached[0] + w - 1) if len(reached) else None,
                generations=int(len(tp)))


def unselected_pairings(run, generations, plan: dict) -> dict:
    """Per generation, the fraction of same-generation pairings never selected as a pair that take turns: the best
    A with B's other elites, and A's other elites with the best B (noise-free)."""
    steps = plan["sampling"]["steps"]
    A, B, owner = [], [], []
    for g in generations:
        a, b = run.elites(g)
        for j in range(1, len(b)):
            A.append(a[0]), B.append(b[j]), owner.append(g)
        for j in range(1, len(a)):
            A.append(a[j]), B.append(b[0]), owner.append(g)
    tt, _ = takes_turns_in(np.stack(A), np.stack(B), run.config, steps)
    owner = np.asarray(owner)
    return {int(g): dict(fraction=float(tt[owner == g].mean()), pairings=int(np.sum(owner == g))) for g in generations}


def matched_outcomes(run, generations, base_generations, plan: dict) -> dict:
    """Per matched pair: the trail's centre shift with the evolution's noise, whether it breaks against each
    perturbed recording and with the live partner, and its adaptability against the base generations' partners
    (noise-free and noisy); per matched window, the role switches of every coupling of its pairs."""
    if not generations:
        return dict(pairs={}, chase=[])
    s, m = plan["sampling"], plan["measures"]
    config, steps, seed = run.config, s["steps"], run.seed
    a, b = best_pairs(run, padded(generations))
    t = trails.trails(a, b, config, steps, config.game.sensor_noise, seed)
    a, b = a[:len(generations)], b[:len(generations)]
    shift = [trails.centre_shift(t["noise_free"], t["noisy"], i) for i in range(len(a))]
    # the copies of the last pair have its generation as pair id: the same random directions, the same flags
    rows = [dict(generation=int(g), label="turn-taking") for g in padded(generations)]
    perturbed = evidence.measure_perturbations(run, rows, steps, tuple(m["perturbation_times"]),
                                               (m["perturbation_strength"],), m["perturbation_repeats"], seed)
    broken = claims._broken_by_generation(perturbed)
    base_a, base_b = best_pairs(run, base_generations)
    M, G = len(a), len(base_a)
    i, j = np.repeat(np.arange(M), G), np.tile(np.arange(G), M)  # every matched pair with every base generation
    other = (np.asarray(base_generations)[None, :] != np.asarray(generations)[:, None]).ravel()
    adapt = {}
    for noisy, (amplitude, repeats) in enumerate(((0.0, 1), (config.game.sensor_noise, m["evolution_noise_repeats"]))):
        genomes_a, genomes_b = np.concatenate([a[i], base_a[j]]), np.concatenate([base_b[j], b[i]])
        tt, _ = takes_turns_in(genomes_a, genomes_b, config, steps, amplitude, repeats, seed)
        with_b, with_a = tt[:M * G].reshape(M, G), tt[M * G:].reshape(M, G)  # A_g with B_h; A_h with B_g
        keep = other.reshape(M, G)
        adapt[noisy] = [(with_b[k][keep[k]].mean() + with_a[k][keep[k]].mean()) / 2 for k in range(M)]
    pairs = {int(g): dict(trail_centre_shift=shift[k], adaptability=float(adapt[0][k]),
                          adaptability_noisy=float(adapt[1][k]), **broken.get(int(g), {}))
             for k, g in enumerate(generations)}
    # chasing: every coupling A_x with B_y (x != y) of the matched pairs of one window, all windows in one batch
    width = s["window"]
    by_window: dict = {}
    for k, g in enumerate(generations):
        by_window.setdefault(windows.window_of(g, width), []).append(k)
    couplings = [(w, x, y) for w, members in sorted(by_window.items()) for x in members for y in members if x != y]
    chase = []
    if couplings:
        xs, ys = np.asarray([c[1] for c in couplings]), np.asarray([c[2] for c in couplings])
        _, switches = takes_turns_in(a[xs], b[ys], config, steps)
        chase = [dict(window=int(w), a_generation=int(generations[x]), b_generation=int(generations[y]),
                      switches=round(float(sw), 2)) for (w, x, y), sw in zip(couplings, switches)]
    return dict(pairs=pairs, chase=chase)


STAGES = ("dense replays", "base pairs", "supplement", "section 4.3", "unselected pairings", "matched pairs")
# what a study's rows may need of a seed (timing.needs): the stages each level runs
LEVELS = {"history": (), "dense": STAGES[:1], "all": STAGES}


def measure_seed(run, plan: dict, bar=None, level: str = "all") -> dict:
    """Everything the confirmatory analysis reads of one seed (module docstring), or, for `level` "dense", only
    the dense replays and the history, for "history" only the history (metrics.jsonl: no game replayed); the
    parts not measured are empty, and the file says its level. `bar`: a tqdm of len(LEVELS[level]) steps, each
    stage named on it and counted when done (None: silent)."""
    bar = tqdm(total=len(LEVELS[level]), disable=True) if bar is None else bar
    names = iter(LEVELS[level])

    def stage(compute, *args, **kwargs):
        bar.set_postfix_str(next(names))
        out = compute(*args, **kwargs)
        bar.update()
        return out

    s, lab, m = plan["sampling"], plan["labels"], plan["measures"]
    last = int(run.generations[-1])
    base_gens = list(range(0, last + 1, s["base_step"]))
    dense_gens = list(range(0, last + 1, s["dense_step"]))
    if level != "all":
        dense = stage(dense_replays, run, dense_gens, plan) if level == "dense" else {}
        bar.close()
        return dict(seed=run.seed, last_generation=last, level=level, base_generations=[], dense=dense, base=[],
                    coupling={}, unselected={}, matched=dict(pairs={}, chase=[]), history=history_measures(run, plan))
    dense = stage(dense_replays, run, dense_gens, plan)
    primary = labels_at(dense, lab["primary_threshold"], plan)
    rows = stage(evidence.measure_seed, run, base_gens, s["steps"], s["transient"], tuple(s["finite_time"]),
                 lab["primary_threshold"], tuple(m["noise_levels"]), m["noise_repeats"], m["switch_window"],
                 m["permutations"], seed=run.seed)
    for r in rows:
        r["label_classify"], r["label"] = r["label"], primary[r["generation"]]
    supplement = stage(evidence.measure_supplement, run, rows, s["steps"], s["transient"], lab["primary_threshold"],
                       m["evolution_noise_repeats"], seed=run.seed)
    perturbed = stage(evidence.measure_perturbations, run, rows, s["steps"], tuple(m["perturbation_times"]),
                      (m["perturbation_strength"],), m["perturbation_repeats"], run.seed)
    base = claims.merge(rows, supplement, perturbed)
    for r in base:
        r.pop("labels_rounding", None), r.pop("label_majority", None)  # the dense replays label every pair
    matched = matched_generations(dense, plan)
    c = supplement["coupling"]
    unselected = stage(unselected_pairings, run, base_gens, plan)
    outcomes = stage(matched_outcomes, run, matched, base_gens, plan)
    bar.close()
    return dict(seed=run.seed, last_generation=last, base_generations=base_gens, dense=dense, base=base,
                coupling=dict(turn_taking=c["turn_taking"], genome_distance_b=c["genome_distance_b"]),
                unselected=unselected, matched=outcomes, history=history_measures(run, plan))
