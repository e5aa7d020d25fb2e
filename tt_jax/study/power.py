"""Power before the first run (docs/studies.md, "Can it decide?"): simulated studies decided by the plan's own
test, correction and words, at its own looks.

A simulated study draws every arm's seeds, decides each look's rows exactly as `tt_jax.study.decision` decides
the real study (the rank test or the sign test, Holm within the family at its registered size m, at the look's
alpha, the word), and walks the looks with `tt_jax.study.sequential.walk`. The bootstrap interval is not drawn:
it can only change "no effect", never reproduced or contradicted, so power is exact without it, and the
expected seeds assume no row stops early for "no effect" (an upper bound).

Where the seeds come from:
- **a pilot** (a decided study's results.json): each arm's seeds are resampled with replacement, a seed's values
  of every row together (so rows measured on the same seed stay as correlated as they were), with a smoothed
  bootstrap's jitter (a normal of Silverman's bandwidth, per row and arm) so that resampled seeds are not tied
  copies; a seed undefined in the pilot is undefined in the draw, so undefinedness is planned for too;
- **an assumed effect**: a comparison's X ~ N(shift, sd) and Y ~ N(0, sd), a paper claim's effects ~ N(effect, sd).

A pilot's effect is chosen after its data, and so optimistic; `shrink` (e.g. 0.75) plans for a smaller effect
than the pilot saw: a comparison's X draws move towards Y by (1 - shrink) times the pilot's Hodges-Lehmann shift,
a paper claim's effects towards the null by (1 - shrink) times their median distance from it (the spread is
kept; a rank test sees only the shift).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tt_jax.study import decision, sequential


@dataclass(frozen=True)
class Row:
    """One row as the simulation needs it: comparisons read arms (X, Y), paper claims one arm."""
    name: str
    family: str
    kind: str  # "comparison" or "paper"
    arms: tuple[str, ...]
    direction: int
    null: float = 0.0
    band: float | None = None
    claim_kind: str = "effect"  # a paper claim's kind: "occurs" effects are 0 or 1


def decide_look(rows: list[Row], values: dict, n: int, alpha: float, family_sizes: dict) -> dict:
    """{row name: word} of one look on the first n seeds an arm of `values` ({row name: (x, y)} for a
    comparison, {row name: effects} for a paper claim; nan undefined)."""
    numbers = []
    for r in rows:
        if r.kind == "comparison":
            x, y = (v[:n] for v in values[r.name])
            x, y = x[~np.isnan(x)], y[~np.isnan(y)]
            if len(x) == 0 or len(y) == 0:
                numbers.append(dict(name=r.name, family=r.family, p=float("nan"), k=0, against=0, defined=0,
                                    test="two groups"))
                continue
            shift = decision.hodges_lehmann(x, y)
            numbers.append(dict(name=r.name, family=r.family, p=decision.rank_test(x, y)["p"],
                                k=int(shift * r.direction > 0), against=int(shift * r.direction < 0),
                                defined=int(min(len(x), len(y))), test="two groups"))
        else:
            effects = values[r.name][:n]
            test = decision.sign_test(dict(enumerate(effects.tolist())), r.direction, r.null)
            numbers.append(dict(name=r.name, family=r.family, p=test["p"], k=test["k"], against=test["against"],
                                defined=test["defined"], test="sign"))
    words = {}
    for family in dict.fromkeys(r.family for r in rows):
        members = [x for x in numbers if x["family"] == family]
        m = family_sizes[family]
        adjusted = decision.holm({x["name"]: x["p"] for x in members}, m)
        for x in members:
            least = (decision.two_group_n_min(m, alpha) if x["test"] == "two groups" else decision.n_min(m, alpha))
            words[x["name"]] = decision.word(adjusted[x["name"]], x["k"], x["against"], x["defined"],
                                             [float("nan")] * 2, 0.0, None, m, alpha, least)
    return words


def simulate(rows: list[Row], draw, looks: list[int], alphas: list[float], family_sizes: dict,
             studies: int, *, seed: int = 0) -> dict:
    """Power and seeds of `studies` simulated studies. `draw(rng, n)` gives one study's values at n seeds an arm
    (as decide_look reads them). Returns, per row, the fraction reproduced and contradicted; the fraction of
    studies that stopped at each look; the expected seeds an arm; and the fraction where every row was
    reproduced."""
    rng = np.random.default_rng(seed)
    reproduced = {r.name: 0 for r in rows}
    contradicted = {r.name: 0 for r in rows}
    stopped = [0] * len(looks)
    seeds = 0
    every = 0
    for _ in range(studies):
        values = draw(rng, looks[-1])
        reached = sequential.walk(looks, looks[-1],
                                  lambda k, n: decide_look(rows, values, n, alphas[k - 1], family_sizes))
        last = reached[-1]
        final = {name: reached[last["decided"][name] - 1]["words"][name] if name in last["decided"] else w
                 for name, w in last["words"].items()}
        for name, w in final.items():
            reproduced[name] += w == "reproduced"
            contradicted[name] += w == "contradicted"
        every += all(w == "reproduced" for w in final.values())
        stopped[last["look"] - 1] += 1
        seeds += last["seeds"]
    return dict(studies=studies, reproduced={k: v / studies for k, v in reproduced.items()},
                contradicted={k: v / studies for k, v in contradicted.items()},
                stopped_at=[s / studies for s in stopped], expected_seeds=seeds / studies,
                all_reproduced=every / studies)


# --- where the seeds come from --------------------------------------------------------------------------------

def silverman(values) -> float:
    """Silverman's rule-of-thumb bandwidth 0.9 min(sd, IQR / 1.34) n^(-1/5); 0 for fewer than 2 values."""
    v = np.asarray(values, float)
    if len(v) < 2:
        return 0.0
    sd = float(np.std(v, ddof=1))
    iqr = float(np.subtract(*np.percentile(v, [75, 25]))) / 1.34
    spread = min(sd, iqr) if iqr > 0 else sd
    return 0.9 * spread * len(v) ** -0.2


def from_pilot(rows: list[Row], pilot: dict, shrink: float = 1.0):
    """A `draw` resampling a decided study's per-seed values (module docstring). `pilot`: {row name: {arm:
    {seed: value or None}}}, the pilot's rows matched to ours."""
    arms = sorted({a for r in rows for a in r.arms})
    seeds = {a: sorted({s for r in rows if a in r.arms for s in pilot[r.name][a]}) for a in arms}
    table = {(r.name, a): np.asarray([np.nan if pilot[r.name][a].get(s) is None else pilot[r.name][a][s]
                                      for s in seeds[a]], float) for r in rows for a in r.arms}
    width = {key: silverman(v[~np.isnan(v)]) for key, v in table.items()}
    moved = {}  # what shrinking takes off the first arm's draws: (1 - shrink) times the pilot's effect
    for r in rows:
        first = table[(r.name, r.arms[0])]
        first = first[~np.isnan(first)]
        if r.kind == "comparison":
            other = table[(r.name, r.arms[1])]
            other = other[~np.isnan(other)]
            effect = decision.hodges_lehmann(first, other) if len(first) and len(other) else 0.0
        else:
            effect = float(np.median(first)) - r.null if len(first) and r.claim_kind != "occurs" else 0.0
        moved[r.name] = (1 - shrink) * effect

    def draw(rng, n: int) -> dict:
        picked = {a: rng.integers(0, len(seeds[a]), n) for a in arms}
        out = {}
        for r in rows:
            arm_values = []
            for i, a in enumerate(r.arms):
                v = table[(r.name, a)][picked[a]]
                if r.claim_kind != "occurs":
                    v = v + rng.normal(0.0, width[(r.name, a)], n) - (moved[r.name] if i == 0 else 0.0)
                arm_values.append(v)
            out[r.name] = tuple(arm_values) if r.kind == "comparison" else arm_values[0]
        return out

    return draw


def from_assumption(rows: list[Row], effects: dict):
    """A `draw` from assumed effects: {row name: (effect, sd)}; a comparison's effect is the shift X - Y."""
    def draw(rng, n: int) -> dict:
        out = {}
        for r in rows:
            effect, sd = effects[r.name]
            if r.kind == "comparison":
                out[r.name] = (rng.normal(effect, sd, n), rng.normal(0.0, sd, n))
            else:
                out[r.name] = rng.normal(r.null + effect, sd, n)
        return out

    return draw


def seeds_for_power(rows: list[Row], draw, alpha: float, family_sizes: dict, target: float = 0.8,
                    studies: int = 1000, most: int = 64, *, seed: int = 0) -> dict:
    """Per row, the fewest seeds an arm at which a single look at the whole alpha reproduces it in at least
    `target` of the simulated studies (searched over 4, 6, ..., most), or None where `most` is not enough; and
    the power at each size tried."""
    sizes = list(range(4, most + 1, 2))
    found: dict = {r.name: None for r in rows}
    curve: dict = {r.name: {} for r in rows}
    for n in sizes:
        result = simulate(rows, draw, [n], [alpha], family_sizes, studies, seed=seed)
        for r in rows:
            curve[r.name][n] = result["reproduced"][r.name]
            if found[r.name] is None and result["reproduced"][r.name] >= target:
                found[r.name] = n
        if all(v is not None for v in found.values()):
            break
    return dict(target=target, studies=studies, seeds=found, power=curve)


def undefined_rate(values) -> float:
    """The fraction of a pilot arm's seeds whose value is undefined."""
    v = list(values)
    return sum(x is None or (isinstance(x, float) and math.isnan(x)) for x in v) / len(v) if v else float("nan")
