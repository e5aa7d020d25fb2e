"""The confirmatory study's claims (docs/preregistration.md): the registered plan, and one small function per claim
(its per-seed effect and the pairs it rests on). The claims are decided across seeds by the one study flow
(`tt_jax.study.flow`, reading the plan as a catalog: studies/confirmatory and studies/exploratory), as any
study's are.

The plan (`tt_jax/data/confirmatory_plan.json`, shipped in the package) and `CLAIMS` name the same claims;
`load_plan` refuses a plan whose SHA-256 differs from the one registered beside it (`.sha256`), a plan naming a
claim this module does not measure (or the converse), and label constants that differ from the code's.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tt_jax.config import ConfigError
from tt_jax.study import stats
from tt_jax.turn_taking.study import windows
from tt_jax.study import plan as registry
from tt_jax.study.stats import median_or_nan, spearman_rho
from tt_jax.turn_taking.analysis import attractors, targets
from tt_jax.turn_taking.study.confirmatory_measure import labels_at

PLAN = Path("tt_jax/data/confirmatory_plan.json")  # the checkout's copy, as the commands' defaults name it
ADDENDUM = Path("docs/results/confirmatory/addendum.json")
TT = ("regular", "chaotic")


# --- the plan ---------------------------------------------------------------------------------------------

def load_plan(path: Path = PLAN) -> dict:
    """The plan, after checking it is the registered one (module docstring)."""
    plan, have = registry.registered(path, "plan", PLAN)
    names = [c["name"] for c in plan["claims"] if c["kind"] != "not tested"]
    if sorted(names) != sorted(CLAIMS):
        raise ConfigError(
            f"{path} and tt_jax.turn_taking.study.confirmatory name different claims: only in the "
            f"plan {sorted(set(names) - set(CLAIMS))}, only in the code {sorted(set(CLAIMS) - set(names))}"
        )
    check_labels(plan["labels"], path)
    plan["sha256"] = have
    return plan


def check_labels(labels: dict, where) -> None:
    """A plan's `labels` against this model's code: the turn-taking criterion (min_switches, max_share) is
    `targets`' own, and the primary threshold is one of the thresholds."""
    if (labels["min_switches"], labels["max_share"]) != (targets.MIN_SWITCHES, targets.MAX_SHARE):
        raise ConfigError(f"{where}: the labels' min_switches and max_share ({labels['min_switches']}, "
                          f"{labels['max_share']}) differ from tt_jax.turn_taking.analysis.targets "
                          f"({targets.MIN_SWITCHES}, {targets.MAX_SHARE})")
    if labels["primary_threshold"] not in labels["thresholds"]:
        raise ConfigError(f"{where}: labels.primary_threshold is not one of labels.thresholds")


def load_addendum(path: Path, plan: dict) -> dict:
    """An addendum to the plan, checked as `tt_jax.study.plan.load_addendum` checks one."""
    return registry.load_addendum(path, plan, ADDENDUM)


def addendum_effect(measured: dict) -> dict:
    """The addendum's row on one seed: occurs (1) when a base pair has three attractors and noise-driven
    transitions, with the seed's pair counts."""
    counts = attractors.seed_counts(measured)
    return _result(float(counts["three_with_transitions"] >= 1), counts)


# --- one seed's view ----------------------------------------------------------------------------------------

class Seed:
    """One seed's measured numbers (confirmatory_measure.measure_seed, in canonical order: common.canonical) read
    at one label threshold."""

    def __init__(self, data: dict, plan: dict, threshold: float):
        self.data, self.plan, self.threshold = data, plan, threshold
        self.labels = labels_at(data["dense"], threshold, plan)
        # the base rows labelled at this threshold: copies, since the views of every threshold share `data`
        self.base = [dict(r, label=self.labels[r["generation"]]) for r in data["base"]]
        width = plan["sampling"]["window"]
        self.width = width
        measured = data["matched"]["pairs"]
        gens = sorted(self.labels)
        matched = windows.matched_windows(gens, [self.labels[g] for g in gens], width)
        # the pairs this threshold's label rows compare: turn-taking, in a window matched at this threshold
        self.matched = {int(g): v for g, v in measured.items() if self.labels[int(g)] in TT
                        and windows.window_of(int(g), width) in matched}
        self.min_pairs = plan["rule"]["min_pairs"]

    def tt_base(self, rows=None):
        return [r for r in (self.base if rows is None else rows) if r["label"] in TT]

    def half(self, late: bool):
        h = self.plan["sampling"]["half"]
        return [r for r in self.tt_base() if (r["generation"] >= h) == late]

    def matched_effect(self, outcome) -> dict:
        gens = sorted(self.matched)
        ys = [outcome(self.matched[g]) for g in gens]
        r = windows.matched_effect(gens, [self.labels[g] for g in gens], ys, self.width, self.min_pairs)
        return dict(effect=r["effect"], pairs=dict(regular=r["regular_pairs"], chaotic=r["chaotic_pairs"],
                                                   windows=len(r["windows"])), why=r["why"])


def _enough(groups: dict, least: int) -> str | None:
    short = {k: len(v) for k, v in groups.items() if len(v) < least}
    return None if not short else ", ".join(f"{n} {k}" for k, n in short.items()) + f" (at least {least} needed)"


def _result(effect, pairs: dict, why: str | None = None) -> dict:
    return dict(effect=float("nan") if why else float(effect), pairs=pairs, why=why)


# --- the claims: one function each, returning the seed's effect and the pairs it rests on -----------------------

CLAIMS: dict = {}


def claim(name):
    def register(f):
        CLAIMS[name] = f
        return f
    return register


@claim("turn_taking_evolves")
def _(s: Seed) -> dict:
    f = s.data["history"]["evolves_fraction"]
    return _result(float(f > 0.5), dict(generations=s.plan["measures"]["evolves_last"], fraction=f))


@claim("turn_taking_established_late")
def _(s: Seed) -> dict:
    g = s.data["history"]["established_generation"]
    ref = s.plan["measures"]["established_reference"]
    if g is None:
        return _result(None, dict(generation=None), "the running mean never reaches 0.5")
    return _result(math.log10(g / ref), dict(generation=g))


@claim("regular_before_chaotic")
def _(s: Seed) -> dict:
    reg = [g for g, lab in s.labels.items() if lab == "regular"]
    cha = [g for g, lab in s.labels.items() if lab == "chaotic"]
    why = _enough(dict(regular=reg, chaotic=cha), s.min_pairs)
    pairs = dict(regular=len(reg), chaotic=len(cha))
    if why:
        return _result(None, pairs, why)
    return _result(stats.auc(cha, reg) - 0.5, pairs)


@claim("chaotic_trails_move_with_noise")
def _(s: Seed) -> dict:
    return s.matched_effect(lambda p: math.log10(max(p["trail_centre_shift"], 1e-6)))


def _circle_chain(r) -> bool:
    return bool(r["noise_free_one_sided"] and r["closed_orbit"] and not r.get("turn_taking_at_noise_0.02", False)
                and r["noise_induced"])


@claim("noise_induced_turn_taking")
def _(s: Seed) -> dict:
    k = sum(_circle_chain(r) for r in s.base)
    return _result(float(k >= 1), dict(pairs=len(s.base), chains=k))


def _worse(r):
    return min(r["skill_a"], r["skill_b"])


@claim("both_predict_late")
def _(s: Seed) -> dict:
    late = s.half(True)
    why = _enough(dict(late_turn_taking_pairs=late), s.min_pairs)
    return _result(None if why else median_or_nan([_worse(r) for r in late]), dict(late=len(late)), why)


def _halves(s: Seed, value) -> dict:
    early, late = s.half(False), s.half(True)
    why = _enough(dict(early_turn_taking_pairs=early, late_turn_taking_pairs=late), s.min_pairs)
    pairs = dict(early=len(early), late=len(late))
    if why:
        return _result(None, pairs, why)
    return _result(value(early, late), pairs)


@claim("one_first_both_later_gap")
def _(s: Seed) -> dict:
    gap = lambda rows: median_or_nan([abs(r["skill_a"] - r["skill_b"]) for r in rows])
    return _halves(s, lambda early, late: gap(early) - gap(late))


@claim("one_first_both_later_worse")
def _(s: Seed) -> dict:
    worse = lambda rows: median_or_nan([_worse(r) for r in rows])
    return _halves(s, lambda early, late: worse(late) - worse(early))


@claim("error_rises_at_switches")
def _(s: Seed) -> dict:
    rows = [r for r in s.tt_base() if r["predicts"] and r["switch_ratio"] is not None
            and r["persistence_switch_ratio"] is not None]
    why = _enough(dict(predicting_turn_taking_pairs=rows), s.min_pairs)
    value = None if why else median_or_nan([r["switch_ratio"] - r["persistence_switch_ratio"] for r in rows])
    return _result(value, dict(pairs=len(rows)), why)


def _breaks(reading: str):
    key = f"broken_{reading}_virtual"

    def measure(s: Seed) -> dict:
        return s.matched_effect(lambda p: float("nan") if p.get(key) is None else float(p[key]))
    return measure


for _reading in ("trail", "blip", "noise", "heading", "open_loop", "senses"):
    CLAIMS[f"recording_breaks_chaotic_{_reading}"] = _breaks(_reading)


@claim("live_partner_copes")
def _(s: Seed) -> dict:
    rows = [r for r in s.tt_base() if r.get("broken_trail_virtual") is not None
            and r.get("broken_trail_live") is not None]
    why = _enough(dict(assessable_turn_taking_pairs=rows), s.min_pairs)
    if why:
        return _result(None, dict(pairs=len(rows)), why)
    return _result(np.mean([r["broken_trail_virtual"] for r in rows]) - np.mean([r["broken_trail_live"] for r in rows]),
                   dict(pairs=len(rows)))


def _adaptability(r) -> float:
    return (r["adaptability_tt_a"] + r["adaptability_tt_b"]) / 2


@claim("adaptability_rises")
def _(s: Seed) -> dict:
    rho = spearman_rho([r["generation"] for r in s.base], [_adaptability(r) for r in s.base])
    why = "adaptability (or the generation) is constant over the base pairs" if math.isnan(rho) else None
    return _result(rho, dict(pairs=len(s.base)), why)


@claim("chaotic_more_adaptable")
def _(s: Seed) -> dict:
    return s.matched_effect(lambda p: p["adaptability"])


@claim("chaotic_more_adaptable_noisy")
def _(s: Seed) -> dict:
    return s.matched_effect(lambda p: p["adaptability_noisy"])


def _couplings(s: Seed):
    tt = np.asarray(s.data["coupling"]["turn_taking"], float)
    off = ~np.eye(len(tt), dtype=bool)
    return tt, off


@claim("new_couplings_worse")
def _(s: Seed) -> dict:
    tt, off = _couplings(s)
    why = _enough(dict(base_generations=range(len(tt))), s.min_pairs)
    return _result(None if why else np.mean(np.diag(tt)) - np.mean(tt[off]),
                   dict(original=len(tt), new=int(off.sum())), why)


@claim("new_couplings_worse_than_unselected")
def _(s: Seed) -> dict:
    tt, off = _couplings(s)
    unselected = [v["fraction"] for v in s.data["unselected"].values()]
    pairings = sum(v["pairings"] for v in s.data["unselected"].values())
    why = _enough(dict(base_generations=unselected), s.min_pairs)
    return _result(None if why else np.mean(unselected) - np.mean(tt[off]),
                   dict(unselected=pairings, new=int(off.sum())), why)


@claim("closer_genomes_collaborate")
def _(s: Seed) -> dict:
    tt, off = _couplings(s)
    distance = np.asarray(s.data["coupling"]["genome_distance_b"], float)
    rho = spearman_rho(distance[off], tt[off])
    why = "turn-taking or the genome distance is constant over the new couplings" if math.isnan(rho) else None
    return _result(rho, dict(new=int(off.sum())), why)


@claim("regular_with_chaotic_chases")
def _(s: Seed) -> dict:
    """Per matched window, P(<= 1 switch) among regular x chaotic couplings - among chaotic x chaotic, weighted
    n_mixed n_cc / (n_mixed + n_cc) over the windows that have both."""
    groups: dict = {}
    for c in s.data["matched"]["chase"]:
        la, lb = s.labels[c["a_generation"]], s.labels[c["b_generation"]]
        if c["a_generation"] not in s.matched or c["b_generation"] not in s.matched:
            continue
        kind = "mixed" if {la, lb} == set(TT) else ("chaotic" if la == lb == "chaotic" else None)
        if kind:
            groups.setdefault(c["window"], {"mixed": [], "chaotic": []})[kind].append(c["switches"] <= 1)
    numerator = weights = 0.0
    mixed = both = 0
    for g in groups.values():
        if g["mixed"] and g["chaotic"]:
            w = len(g["mixed"]) * len(g["chaotic"]) / (len(g["mixed"]) + len(g["chaotic"]))
            numerator += w * (np.mean(g["mixed"]) - np.mean(g["chaotic"]))
            weights += w
            mixed, both = mixed + len(g["mixed"]), both + len(g["chaotic"])
    pairs = s.matched_effect(lambda p: 0.0)["pairs"]
    why = _enough(dict(regular_pairs=range(pairs["regular"]), chaotic_pairs=range(pairs["chaotic"])), s.min_pairs)
    if not why and weights == 0:
        why = "no matched window has both regular x chaotic and chaotic x chaotic couplings"
    return _result(None if why else numerator / weights, dict(**pairs, mixed_couplings=mixed, chaotic_couplings=both),
                   why)
