"""Power before the first run (docs/studies.md, "Can it decide?"): simulated studies decided by the plan's own
test, correction and words, at its own looks.

A simulated study draws every arm's seeds, decides each look's rows by the real study's decision
(`tt_jax.study.decision.summarise_shift` or `summarise`, then `decide`: the rank test or the sign test, Holm
within the family at its registered size m, at the look's alpha, the interval at the look's level, the word), and
walks the looks with `tt_jax.study.sequential.walk`. A comparison's exact Moses interval (a rule of
`interval_method` "moses") is drawn, so "no effect" and its stop are simulated too. A bootstrap interval (10,000
resamples a row a look) is not: there the simulation gives "no effect" never, its rate is undefined (None), and
the expected seeds assume no row stops early for "no effect" (an upper bound).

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
from tt_jax.study.words import Word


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


def decide_look(rows: list[Row], values: dict, *, n: int, alpha: float, family_sizes: dict,
                no_effect: decision.NoEffect = decision.NoEffect()) -> dict:
    """{row name: word} of one look on the first n seeds an arm of `values` ({row name: (x, y)} for a
    comparison, {row name: effects} for a paper claim; nan undefined), decided as the real study decides it under
    the rule `no_effect` (its interval drawn only where it is the exact Moses interval)."""
    confidence = no_effect.confidence(alpha)
    numbers = []
    for r in rows:
        if r.kind == "comparison":
            x, y = (dict(enumerate(v[:n].tolist())) for v in values[r.name])
            numbers.append(dict(name=r.name, family=r.family, null=0.0, band=r.band,
                                **decision.summarise_shift(x, y, direction=r.direction, resamples=0,
                                                           interval_method=no_effect.interval_method,
                                                           confidence=confidence)))
        else:
            effects = dict(enumerate(values[r.name][:n].tolist()))
            numbers.append(dict(name=r.name, family=r.family, null=r.null, band=r.band,
                                **decision.summarise(effects, r.direction, null=r.null, kind=r.claim_kind,
                                                     resamples=0)))
    for family in dict.fromkeys(r.family for r in rows):
        given = sum(r.family == family for r in rows)
        if family_sizes[family] != given:
            raise ValueError(f"family {family!r}: {given} rows simulated, registered m {family_sizes[family]}")
    return {r["name"]: r["verdict"] for r in decision.decide(numbers, alpha, edges=no_effect.edges_inside)}


def simulate(rows: list[Row], draw, *, looks: list[int], alphas: list[float], family_sizes: dict,
             studies: int, seed: int = 0, no_effect: decision.NoEffect = decision.NoEffect()) -> dict:
    """Power and seeds of `studies` simulated studies under the rule `no_effect`. `draw(rng, n)` gives one
    study's values at n seeds an arm (as decide_look reads them). Returns, per row, the fraction reproduced,
    contradicted and no effect (None for a row whose interval is not drawn: a bootstrap, or a paper claim); the
    fraction of studies that stopped at each look; the expected seeds an arm; and the fraction where every row
    was reproduced."""
    rng = np.random.default_rng(seed)
    reproduced = {r.name: 0 for r in rows}
    contradicted = {r.name: 0 for r in rows}
    none = {r.name: 0 for r in rows}
    stopped = [0] * len(looks)
    seeds = 0
    every = 0
    for _ in range(studies):
        values = draw(rng, looks[-1])
        reached = sequential.walk(looks, looks[-1],
                                  lambda k, n: decide_look(rows, values, n=n, alpha=alphas[k - 1],
                                                           family_sizes=family_sizes, no_effect=no_effect))
        last = reached[-1]
        final = {name: reached[last["decided"][name] - 1]["words"][name] if name in last["decided"] else w
                 for name, w in last["words"].items()}
        for name, w in final.items():
            reproduced[name] += w == Word.REPRODUCED
            contradicted[name] += w == Word.CONTRADICTED
            none[name] += w == Word.NO_EFFECT
        every += all(w == Word.REPRODUCED for w in final.values())
        stopped[last["look"] - 1] += 1
        seeds += last["seeds"]
    return dict(studies=studies, reproduced={k: v / studies for k, v in reproduced.items()},
                contradicted={k: v / studies for k, v in contradicted.items()},
                no_effect={r.name: none[r.name] / studies if drawn(r, no_effect) else None for r in rows},
                stopped_at=[s / studies for s in stopped], expected_seeds=seeds / studies,
                all_reproduced=every / studies)


def drawn(row: Row, no_effect: decision.NoEffect) -> bool:
    """Whether a simulation draws the row's interval, and so gives its "no effect" (module docstring)."""
    return row.kind == "comparison" and row.band is not None and no_effect.interval_method == "moses"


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


def seeds_for_power(rows: list[Row], draw, *, alpha: float, family_sizes: dict, target: float = 0.8,
                    studies: int = 1000, most: int = 64, seed: int = 0,
                    no_effect: decision.NoEffect = decision.NoEffect()) -> dict:
    """Per row, the fewest seeds an arm at which a single look at the whole alpha reproduces it in at least
    `target` of the simulated studies (searched over 4, 6, ..., most), or None where `most` is not enough; and
    the power at each size tried."""
    sizes = list(range(4, most + 1, 2))
    found: dict = {r.name: None for r in rows}
    curve: dict = {r.name: {} for r in rows}
    for n in sizes:
        result = simulate(rows, draw, looks=[n], alphas=[alpha], family_sizes=family_sizes, studies=studies, seed=seed,
                          no_effect=no_effect)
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
