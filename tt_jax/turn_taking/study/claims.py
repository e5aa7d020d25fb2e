"""The claims table of `docs/results.md`: each claim of the paper's section 4 with one effect per seed
(with its interval within the seed) and k of n seeds in the paper's direction with the sign test of the one
decision rule (`tt_jax.study.decision.sign_test`). No verdict word: the claims' verdicts are the confirmatory
study's (docs/results/confirmatory/table.md); the words an earlier rule gave these rows are kept only as frozen
data (docs/results/evidence/earlier_rule.json) for comparison.md.

Input: per seed, the rows of `evidence.measure_seed`, the section-4.3 numbers of `evidence.measure_perturbations`
and the supplement of `evidence.measure_supplement` (rounding-level labels, closed orbits, coupling matrices).
`merge` joins them into one row per sampled pair; every claim then reads the rows of one seed.

Labels: the claims use each pair's majority label over its original and rounding-level replays
(`label_majority`); `rounding` reports how many labels those replays change.
"""

from __future__ import annotations

import math

import numpy as np


from tt_jax.study import decision, stats
from tt_jax.turn_taking.study import windows
from tt_jax.study.common import cell
from tt_jax.study.stats import block_bootstrap, fisher_exact, median_or_nan, spearman_rho
from tt_jax.turn_taking.analysis import targets

TT = ("regular", "chaotic")
PERTURBATION_STRENGTH = 1.0  # a fifth of a body radius: the "small noise" of section 4.3


def label_effect(rows, outcome, label_key: str = "label_majority", scale: float = 1000.0) -> float:
    """The difference chaotic - regular in `outcome(row)` among the seed's turn-taking pairs with the generation
    held fixed: the label's coefficient in the least-squares fit outcome ~ 1 + generation / scale + chaotic
    (`windows.linear_effect`, fitted by tt_jax.study.sums, not LAPACK, whose last bits depend on the CPU). nan
    without at least one pair of each label and four pairs in all, where an outcome is nan, or where the label is
    confounded with the generation (the fit is rank-deficient: the effect is undefined)."""
    return windows.linear_effect([r["generation"] for r in rows], [r[label_key] for r in rows],
                                 [outcome(r) if r[label_key] in ("regular", "chaotic") else float("nan") for r in rows],
                                 scale)


def order_auc(rows, label_key: str = "label_majority") -> float:
    """P(a chaotic pair's generation > a regular pair's) - 1/2 (ties one half): > 0 when regular pairs come first."""
    reg = [r["generation"] for r in rows if r[label_key] == "regular"]
    cha = [r["generation"] for r in rows if r[label_key] == "chaotic"]
    if not reg or not cha:
        return float("nan")
    return stats.auc(cha, reg) - 0.5


def claim(name: str, section: str, paper: str, measure: str, seeds: dict, statistic, direction: int = 1,
          null: float = 0.0, kind: str = "effect", bootstrap: bool = True, seed: int = 0, **extra) -> dict:
    """One row of the claims table: each seed's effect (statistic of its rows) with its block-bootstrap interval,
    and the decision rule's sign test of the effects (k of n on the paper's side, two-sided p, uncorrected: this
    page registers no family). `seeds`: {seed: rows}."""
    per_seed = {}
    for s, rows in seeds.items():  # in canonical order (tt_jax.study.common.canonical), as the files are read
        effect = statistic(rows)
        per_seed[s] = dict(effect=effect, ci95=(block_bootstrap(rows, statistic, seed=seed + int(s))
                                                if bootstrap and not math.isnan(effect) else None))
    test = decision.sign_test({s: v["effect"] for s, v in per_seed.items()}, direction, null)
    return dict(name=name, section=section, paper=paper, measure=measure, direction=direction, null=null,
                kind=kind, per_seed=per_seed, seeds=len(per_seed), **test, **extra)


def not_tested(name: str, section: str, paper: str, why: str) -> dict:
    return dict(name=name, section=section, paper=paper, measure=why, per_seed={}, seeds=0, k=0, n=0,
                p=float("nan"), not_measured=True)


def merge(rows, supplement, perturbations) -> list[dict]:
    """One row per sampled pair: measure_seed's numbers, the supplement's per-pair numbers, adaptability from the
    coupling matrices, and (for turn-taking pairs) whether the pair breaks against the perturbed recording and
    with the live partner (the paper's shift at strength 1, every t0 pooled; None where not assessable)."""
    by_gen = {p["generation"]: p for p in supplement["pairs"]}
    c = supplement["coupling"]
    tt, tt_noisy = np.asarray(c["turn_taking"], bool), np.asarray(c["turn_taking_noisy"], bool)
    G = len(supplement["generations"])
    off = ~np.eye(G, dtype=bool)
    index = {g: i for i, g in enumerate(supplement["generations"])}
    broken = _broken_by_generation(perturbations)
    out = []
    for r in rows:
        i = index[r["generation"]]
        row = {**r, **by_gen[r["generation"]]}
        row["adaptability_tt_a"] = float(tt[i][off[i]].mean()) if G > 1 else float("nan")
        row["adaptability_tt_b"] = float(tt[:, i][off[:, i]].mean()) if G > 1 else float("nan")
        row["adaptability_tt_noisy_a"] = float(tt_noisy[i][off[i]].mean()) if G > 1 else float("nan")
        row["adaptability_tt_noisy_b"] = float(tt_noisy[:, i][off[:, i]].mean()) if G > 1 else float("nan")
        row.update(broken.get(r["generation"], {}))
        out.append(row)
    return out


def _broken_by_generation(p: dict) -> dict:
    """{generation: {broken_<target>_<partner>: bool or None}} at PERTURBATION_STRENGTH, every t0 pooled."""
    if "assessable" not in p:
        return {}
    si = p["strengths"].index(PERTURBATION_STRENGTH)
    ok = np.asarray(p["assessable"], bool)  # [N, times]
    out = {g: {} for g in p["generations"]}
    for partner in ("virtual", "live"):
        recovered = np.asarray(p[partner]["recovered"], bool)  # [N, targets, times, strengths, repeats]
        for gi, target in enumerate(p["targets"]):
            rec = recovered[:, gi, :, si, :]
            cases = ok.sum(1) * rec.shape[-1]
            failed = ((~rec) & ok[:, :, None]).sum((1, 2))
            for n, g in enumerate(p["generations"]):
                out[g][f"broken_{target}_{partner}"] = bool(failed[n] > cases[n] / 2) if cases[n] > 0 else None
    return out


def _mean(values) -> float:
    v = np.asarray([x for x in values if x is not None], float)
    return float(v.mean()) if len(v) else float("nan")


def _late(rows, fraction: float = 0.5):
    last = max(r["generation"] for r in rows)
    return [r for r in rows if r["generation"] >= fraction * (last + 1)]


def _early(rows, fraction: float = 0.5):
    last = max(r["generation"] for r in rows)
    return [r for r in rows if r["generation"] < fraction * (last + 1)]


def adapt(r) -> float:
    return (r["adaptability_tt_a"] + r["adaptability_tt_b"]) / 2


def coupling_claims(seeds: dict, supplements: dict) -> dict:
    """Per seed, the section-4.4 effects that read the whole coupling matrix (not one row per pair)."""
    out = {}
    for s, rows in seeds.items():
        c = supplements[s]["coupling"]
        tt = np.asarray(c["turn_taking"], bool)
        switches = np.asarray(c["switches"], float)
        G = len(tt)
        off = ~np.eye(G, dtype=bool)
        labels = np.asarray([r["label_majority"] for r in rows])
        distance = np.asarray(c["genome_distance_b"], float)  # |B_h - B_g|: the new partner's distance from A_g's own
        new = np.asarray([[tt[g, h] for h in range(G) if h != g] for g in range(G)], float).ravel()
        dist = np.asarray([[distance[g, h] for h in range(G) if h != g] for g in range(G)], float).ravel()
        # a regular agent with a chaotic partner: A of a regular pair with B of a chaotic one, and the converse
        reg, cha = labels == "regular", labels == "chaotic"
        mixed = (reg[:, None] & cha[None, :]) | (cha[:, None] & reg[None, :])
        both_chaotic = cha[:, None] & cha[None, :]
        chase = lambda mask: float(np.mean(switches[mask & off] <= 1)) if np.any(mask & off) else float("nan")
        out[s] = dict(
            original_minus_new=float(np.mean(np.diag(tt))) - float(np.mean(tt[off])) if G > 1 else float("nan"),
            distance_rho=spearman_rho(dist, new),
            chase_mixed=chase(mixed), chase_chaotic=chase(both_chaotic),
            chase_excess=chase(mixed) - chase(both_chaotic),
            mixed_pairings=int(np.sum(mixed & off)))
    return out


def section4(seeds: dict, coupling: dict, histories: dict | None = None, seed: int = 0) -> list[dict]:
    """Every claim of section 4 as a row (see the module docstring). `seeds`: {seed: merged rows};
    `coupling`: coupling_claims(...); `histories`: {seed: run.history()} for the noisy turn-taking of evolution."""
    # the rows in the claims table's order (claims.md, evidence.json): the committed files depend on it
    return [
        *(_turn_taking_evolves(histories) if histories else []),
        _regular_before_chaotic(seeds, seed),
        _chaotic_trails_move_with_noise(seeds, seed),
        _noise_induced_turn_taking(seeds),
        not_tested("three_attractors", "4.1", "a pair with three attractors and noise-driven transitions between them",
                   "no measure of several attractors of one pair was built"),
        _both_predict_late(seeds, seed),
        _one_first_both_later_gap(seeds, seed),
        _one_first_both_later_worse(seeds, seed),
        _error_rises_at_switches(seeds, seed),
        *_recording_breaks_chaotic(seeds, seed),
        _live_partner_copes(seeds, seed),
        _adaptability_rises(seeds, seed),
        _chaotic_more_adaptable(seeds, seed),
        _chaotic_more_adaptable_noisy(seeds, seed),
        *_coupling_matrix_claims(seeds, coupling),
    ]


def _turn_taking(rows) -> list[dict]:
    return [r for r in rows if r["label_majority"] in TT]


def _worse_skill(r) -> float:
    return min(r["skill_a"], r["skill_b"])


def _turn_taking_evolves(histories: dict) -> list[dict]:
    """Section 4.1, turn-taking evolves: read from the evolution's own noisy games, which only the run's history
    holds (hence no row without `histories`)."""
    def noisy_turn_taking(s):
        h = histories[s]
        last = slice(-2000, None)
        return float(np.mean(targets.takes_turns(h["pair_switches"][last], h["pair_turn_share_a"][last])))
    fractions = {s: noisy_turn_taking(s) for s in histories}
    return [claim(
        "turn_taking_evolves", "4.1", "turn-taking evolves in both populations",
        "fraction of the last 2,000 generations whose best pair takes turns in the evolution's own noisy games "
        "(mean switches over the three lengths >= 6, neither agent above 70 % of the turn time); occurs on a "
        "seed when above 1/2", {s: [dict(generation=0, f=fractions[s])] for s in histories},
        lambda rs: rs[0]["f"], null=0.5, kind="occurs", bootstrap=False)]


def _regular_before_chaotic(seeds: dict, seed: int) -> dict:
    """Section 4.1: regular turn-taking first, chaotic later."""
    return claim(
        "regular_before_chaotic", "4.1", "regular turn-taking comes first, chaotic turn-taking later",
        "P(a chaotic pair's generation > a regular pair's) - 1/2 among the seed's sampled best pairs", seeds,
        order_auc, seed=seed)


def _chaotic_trails_move_with_noise(seeds: dict, seed: int) -> dict:
    """Section 4.1: noise moves a chaotic pair's trail, not a regular one's (in log10: the shifts span decades)."""
    return claim(
        "chaotic_trails_move_with_noise", "4.1",
        "regular turn-taking happens at almost the same place with and without noise; chaotic turn-taking does not",
        "chaotic - regular in log10 of the distance between the noise-free and the noisy trails' centres, "
        "generation held fixed (least squares on generation and label, turn-taking pairs)", seeds,
        lambda rs: label_effect(rs, lambda r: math.log10(max(r["trail_centre_shift"], 1e-6))), seed=seed)


def _noise_induced_turn_taking(seeds: dict) -> dict:
    """Section 4.1, noise-induced turn-taking: the paper's whole chain in one pair, with the counts of its first
    links beside it to show where a seed's chain stops."""
    def circle_chain(r):
        return bool(r["noise_free_one_sided"] and r["closed_orbit"] and not r.get("turn_taking_at_noise_0.02", False)
                    and r["noise_induced"])
    return claim(
        "noise_induced_turn_taking", "4.1",
        "without noise the pair falls into a circular attractor in which one agent never gets the turn; small noise "
        "does not break it; above a critical noise the pair takes turns",
        "pairs that are one-sided noise-free on a closed orbit (`periodicity.closed_orbit`), still not taking turns "
        "at noise 0.02, and take turns (switches and share) at a higher level; occurs on a seed with >= 1 such pair",
        seeds, lambda rs: float(sum(circle_chain(r) for r in rs)), kind="occurs", bootstrap=False,
        one_sided_closed={s: sum(bool(r["noise_free_one_sided"] and r["closed_orbit"]) for r in rs)
                          for s, rs in seeds.items()},
        one_sided={s: sum(bool(r["noise_free_one_sided"]) for r in rs) for s, rs in seeds.items()},
        noise_induced_any={s: sum(bool(r["noise_induced"]) for r in rs) for s, rs in seeds.items()})


def _both_predict_late(seeds: dict, seed: int) -> dict:
    """Section 4.2: late in the run both agents predict (the worse one's skill, so that one agent is not enough)."""
    return claim(
        "both_predict_late", "4.2", "after thousands of generations the agents predict their partner's movements",
        "median over the second half's turn-taking pairs of the worse agent's skill against persistence", seeds,
        lambda rs: median_or_nan([_worse_skill(r) for r in _turn_taking(_late(rs))]) if rs else float("nan"), seed=seed)


def _one_first_both_later_gap(seeds: dict, seed: int) -> dict:
    """Section 4.2, one agent first and both later, read as the gap between the agents closing."""
    gap = lambda rs: median_or_nan([abs(r["skill_a"] - r["skill_b"]) for r in _turn_taking(rs)])
    return claim(
        "one_first_both_later_gap", "4.2", "early on one agent predicts far better than the other, later both",
        "median |skill A - skill B| of the first half's turn-taking pairs - that of the second half's", seeds,
        lambda rs: gap(_early(rs)) - gap(_late(rs)) if rs else float("nan"), seed=seed)


def _one_first_both_later_worse(seeds: dict, seed: int) -> dict:
    """Section 4.2, one agent first and both later, read as the worse agent catching up (a gap can also close
    by the better agent getting worse)."""
    worse = lambda rs: median_or_nan([_worse_skill(r) for r in _turn_taking(rs)])
    return claim(
        "one_first_both_later_worse", "4.2", "later both agents predict well",
        "median worse agent's skill of the second half's turn-taking pairs - that of the first half's", seeds,
        lambda rs: worse(_late(rs)) - worse(_early(rs)) if rs else float("nan"), seed=seed)


def _error_rises_at_switches(seeds: dict, seed: int) -> dict:
    """Section 4.2: the error near role switches, less persistence's own rise there (any predictor's error rises
    where the movement changes), only where both agents predict."""
    return claim(
        "error_rises_at_switches", "4.2", "the prediction error rises sharply when the roles switch",
        "median over pairs where both agents beat persistence of (error ratio near switches - persistence's own "
        "ratio at the same steps)", seeds,
        lambda rs: median_or_nan([r["switch_ratio"] - r["persistence_switch_ratio"] for r in _turn_taking(rs)
                                  if r["predicts"] and r["switch_ratio"] is not None
                                  and r["persistence_switch_ratio"] is not None]), seed=seed)


def _recording_breaks_chaotic(seeds: dict, seed: int) -> list[dict]:
    """Section 4.3, one row per perturbation of the recorded partner: the paper's shifted recording and the
    readings of "perturbed" it leaves open."""
    rows = []
    for target, text in (("trail", "the recording shifted from t0 (the paper's reading)"),
                         ("blip", "a one-step blip of the recording"), ("noise", "per-step noise on the recording"),
                         ("heading", "noise on the recorded heading"), ("open_loop", "B re-simulated open-loop"),
                         ("senses", "A's sensors kicked once")):
        key = f"broken_{target}_virtual"
        rows.append(claim(
            f"recording_breaks_chaotic_{target}", "4.3",
            "against a perturbed recorded partner chaotic turn-taking breaks down; regular turn-taking does not",
            f"chaotic - regular in the probability of breaking, {text}, strength 1, every t0 pooled, generation "
            "held fixed (linear probability fit on generation and label)", seeds,
            lambda rs, key=key: label_effect([r for r in rs if r.get(key) is not None], lambda r: float(r[key])),
            seed=seed))
    return rows


def _live_partner_copes(seeds: dict, seed: int) -> dict:
    """Section 4.3: the live partner against the recording, on the same pairs and the same shift."""
    broken = lambda rs, key: _mean([float(r[key]) for r in _turn_taking(rs) if r.get(key) is not None])
    return claim(
        "live_partner_copes", "4.3", "with the live partner the same perturbation does not break turn-taking",
        "fraction of turn-taking pairs that break against the shifted recording - fraction that break with the "
        "live partner (strength 1, every t0 pooled)", seeds,
        lambda rs: broken(rs, "broken_trail_virtual") - broken(rs, "broken_trail_live"), seed=seed)


def _adaptability_rises(seeds: dict, seed: int) -> dict:
    """Section 4.4: later agents adapt better to partners of other generations."""
    return claim(
        "adaptability_rises", "4.4", "agents of later generations adapt to partners of other generations better",
        "Spearman rho of adaptability (fraction of the other sampled generations' partners with which the agent takes "
        "turns, noise-free, mean of A and B) with generation", seeds,
        lambda rs: spearman_rho([r["generation"] for r in rs], [adapt(r) for r in rs]), seed=seed)


def _chaotic_more_adaptable(seeds: dict, seed: int) -> dict:
    """Section 4.4: chaotic agents more adaptable, at a fixed generation (adaptability also rises with it)."""
    return claim(
        "chaotic_more_adaptable", "4.4", "chaotic agents are more adaptable than regular ones",
        "chaotic - regular in adaptability (as above), generation held fixed (least squares on generation and label)",
        seeds, lambda rs: label_effect(rs, adapt), seed=seed)


def _chaotic_more_adaptable_noisy(seeds: dict, seed: int) -> dict:
    """Section 4.4: the same with the evolution's noise, the condition the agents were selected in."""
    return claim(
        "chaotic_more_adaptable_noisy", "4.4", "chaotic agents are more adaptable than regular ones (with noise)",
        "as above with the evolution's noise (turn-taking of the mean of 2 noisy games)", seeds,
        lambda rs: label_effect(rs, lambda r: (r["adaptability_tt_noisy_a"] + r["adaptability_tt_noisy_b"]) / 2),
        seed=seed)


def _coupling_matrix_claims(seeds: dict, coupling: dict) -> list[dict]:
    """Section 4.4's claims on the whole coupling matrix: one number per seed (`coupling_claims`), so no
    bootstrap over the seed's pairs."""
    return [claim(name, "4.4", paper, measure, {s: [dict(generation=0, v=coupling[s][key])] for s in seeds},
                  lambda rs: rs[0]["v"], direction=direction, bootstrap=False)
            for name, paper, measure, key, direction in (
                ("new_couplings_worse", "new couplings do worse than the original pairs",
                 "fraction of original pairs (the matrix's diagonal) taking turns - fraction of new couplings "
                 "(off-diagonal)", "original_minus_new", 1),
                ("closer_genomes_collaborate", "genetically closer agents collaborate better",
                 "Spearman rho of |B_h - B_g| (the new partner's genome distance from A_g's own partner) with whether "
                 "A_g and B_h take turns; the paper's direction is negative", "distance_rho", -1),
                ("regular_with_chaotic_chases",
                 "a regular agent with a chaotic partner: one always chases, the roles do not change",
                 "fraction of regular x chaotic new couplings with at most one switch - the same fraction "
                 "among chaotic x chaotic couplings", "chase_excess", 1))]


def generation_by_label(seeds: dict) -> dict:
    """The median generation of each (majority) label's sampled pairs, all seeds: what a label comparison that
    ignored the generation would confound."""
    rows = [r for rs in seeds.values() for r in rs]
    return {kind: dict(pairs=sum(r["label_majority"] == kind for r in rows),
                       median_generation=median_or_nan([r["generation"] for r in rows if r["label_majority"] == kind]))
            for kind in ("regular", "chaotic", "no turn-taking")}


def rounding(seeds: dict) -> dict:
    """How many labels the rounding-level replays change: per seed and in all, the pairs whose turn-taking label
    (taking turns or not) or whose regular/chaotic label (among pairs taking turns in the original) differs in
    at least one replay, and those whose majority label differs from the original's."""
    def counts(rs):
        tt_flip = sum(any((x in TT) != (r["label"] in TT) for x in r["labels_rounding"]) for r in rs)
        rc = [r for r in rs if r["label"] in TT]
        rc_flip = sum(any(x in TT and x != r["label"] for x in r["labels_rounding"]) for r in rc)
        return dict(pairs=len(rs), turn_taking_label_changes=tt_flip, turn_taking_pairs=len(rc),
                    regular_chaotic_label_changes=rc_flip,
                    majority_differs=sum(r["label_majority"] != r["label"] for r in rs),
                    regular_original=sum(r["label"] == "regular" for r in rs),
                    regular_majority=sum(r["label_majority"] == "regular" for r in rs))
    per_seed = {s: counts(rs) for s, rs in seeds.items()}
    total = {k: sum(v[k] for v in per_seed.values()) for k in next(iter(per_seed.values()))}
    return dict(per_seed=per_seed, total=total)


def perturbation_secondary(pooled_rows, curves: dict, perturbations: dict) -> dict:
    """Section 4.3's pair-level numbers beside the seed-level claims: Fisher's exact test of chaotic against
    regular per reading and strength (recorded partner, every t0 pooled; pairs pooled over seeds, secondary), the
    AUCs of lambda_{A|B} with their direction, the levels of the median departure curves (median over the steps
    from t0 + 300 to the end of each seed's median curve, then the median over seeds), and the median time to
    divergence at 5, 20 and 50 units."""
    fisher = []
    for row in pooled_rows:
        if row["time"] != "all":
            continue
        reg, cha = row["regular"], row["chaotic"]
        test = fisher_exact(cha["broken"], cha["pairs"], k0=reg["broken"], n0=reg["pairs"])
        auc = row["auc"]["auc"]
        fisher.append(dict(partner=row["partner"], target=row["target"], strength=row["strength"],
                           chaotic=f"{cha['broken']}/{cha['pairs']}", regular=f"{reg['broken']}/{reg['pairs']}",
                           fisher_p=test["p"], odds_ratio=test["odds_ratio"], auc_lambda=auc,
                           auc_direction=("higher lambda breaks more" if auc > 0.5 else "higher lambda breaks less")
                           if auc == auc else None,
                           auc_p=row["auc"]["p_permutation"], auc_broken=row["auc"]["broken"]))
    first = next((p for p in perturbations.values() if "curves" in p), None)
    levels = {}
    if first is not None:
        t0 = first["times"][0]
        for kind in TT:
            have = [p for p in perturbations.values() if kind in p.get("curves", {})]
            for partner in ("virtual", "live"):
                for g, target in enumerate(first["targets"]):
                    for si, strength in enumerate(first["strengths"]):
                        per_seed = [float(np.median(np.asarray(p["curves"][kind][partner])[g, si][(t0 + 300) // 10:]))
                                    for p in have]
                        if per_seed:
                            levels.setdefault(kind, []).append(dict(partner=partner, target=target, strength=strength,
                                                                    level=float(np.median(per_seed)),
                                                                    seeds=len(per_seed)))
    return dict(fisher=fisher, curve_levels=levels, time_to_divergence_at=_ttd_at(curves, perturbations))


def _ttd_at(seeds: dict, perturbations: dict) -> list[dict]:
    """Median time to divergence (steps; a case that never diverges counts as longer than any) at each threshold,
    per label, partner and target, strength 1, every t0 pooled, over the turn-taking pairs of every seed."""
    out = []
    first = next((p for p in perturbations.values() if "time_to_divergence_at" in p.get("virtual", {})), None)
    if first is None:
        return out
    si = first["strengths"].index(PERTURBATION_STRENGTH)
    for partner in ("virtual", "live"):
        for gi, target in enumerate(first["targets"]):
            for ti, threshold in enumerate(first["divergence_thresholds"]):
                values = {kind: [] for kind in TT}
                for s, p in perturbations.items():
                    if "time_to_divergence_at" not in p.get(partner, {}):
                        continue
                    labels = {r["generation"]: r["label_majority"] for r in seeds[s]}
                    ttd = np.asarray(p[partner]["time_to_divergence_at"], float)[:, gi, :, si, :, ti]
                    for n, g in enumerate(p["generations"]):
                        if labels[g] in TT:
                            per_case = np.where(ttd[n] < 0, np.inf, ttd[n]).ravel()
                            values[labels[g]].append(float(np.median(per_case)))
                row = dict(partner=partner, target=target, threshold=threshold)
                for kind in TT:
                    v = np.asarray(values[kind])
                    median = float(np.median(v)) if len(v) else float("nan")
                    row[kind] = dict(pairs=len(v), median=median if np.isfinite(median) else None,
                                     median_never_diverges=bool(np.isinf(median)), never=int(np.sum(np.isinf(v))))
                out.append(row)
    return out


def markdown_table(rows: list[dict]) -> str:
    """The claims table of docs/results.md: per claim each seed's effect, k of n and the sign test's p (two-sided,
    uncorrected). No verdict column: the verdicts are the confirmatory study's."""
    seeds = sorted({int(s) for r in rows for s in r["per_seed"]})
    head = "| § | claim | measure (paper's direction) | " + " | ".join(f"seed {s}" for s in seeds) + \
        " | k of n | sign test p |"
    lines = [head, "|" + "---|" * (len(seeds) + 5)]
    for r in rows:
        effects = []
        for s in seeds:
            v = r["per_seed"].get(s, r["per_seed"].get(str(s)))
            e = None if v is None else v["effect"]
            effects.append("—" if e is None or e != e else f"{e:.3g}")
        side = {1: "> ", -1: "< "}.get(r.get("direction"), "")
        null = r.get("null", 0.0)
        what = "" if r.get("not_measured") else \
            (f" (occurs on a seed where {side}{null:g})" if r.get("kind") == "occurs" else f" (paper: {side}{null:g})")
        p = r["p"] if r.get("kind") != "occurs" else float("nan")
        k_of_n = f"{r['k']} of {r['seeds']}" if r.get("kind") == "occurs" else f"{r['k']} of {r['n']}"
        lines.append(f"| {r['section']} | {cell(r['paper'])} | {cell(r['measure'] + what)} | " + " | ".join(effects) +
                     f" | {k_of_n if r['seeds'] else '—'} | {'—' if p != p else f'{p:.2g}'} |")
    return "\n".join(lines)
