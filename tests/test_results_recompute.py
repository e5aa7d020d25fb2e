"""Every row of the committed confirmatory tables (the confirmatory seeds and the exploratory twin) recomputed from
its per-seed effects under the plan's wording (docs/preregistration.md, "The decision rule"), by code written
here from that wording and not by tt_jax.study.decision: the sign test, Holm within the family at its
registered size (the plan's rows per family, the addendum's row in a family of its own), n_min, the bootstrap
interval and the words."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

FOLDER = Path("docs/results/confirmatory")
PLAN = json.loads(Path("tt_jax/data/confirmatory_plan.json").read_text())
ADDENDUM = json.loads((FOLDER / "addendum.json").read_text())
SIZES = {}
for c in PLAN["claims"] + [ADDENDUM["claim"]]:
    if c["family"] is not None:
        SIZES[c["family"]] = SIZES.get(c["family"], 0) + 1
RULE = PLAN["rule"]


def num(x) -> float:
    """A number of the JSON, where an undefined one is written null."""
    return float("nan") if x is None else float(x)


def effects(per_seed: dict) -> dict:
    out = {}
    for s, v in per_seed.items():
        e = v["effect"]
        out[s] = None if e is None or (isinstance(e, float) and math.isnan(e)) else float(e)
    return out


def sign(row_effects: dict, direction, null):
    values = [e for e in row_effects.values() if e is not None]
    k = sum((e - null) * direction > 0 for e in values)
    against = sum((e - null) * direction < 0 for e in values)
    n = k + against
    p = sps.binomtest(k, n, 0.5).pvalue if n else float("nan")
    return k, against, len(values), p


def holm(ps: dict, m: int) -> dict:
    """The plan: Holm's step-down at the family's size m; a row with no p ranks last, as p = 1."""
    tested = sorted((p, name) for name, p in ps.items() if not math.isnan(p))
    out, running = {}, 0.0
    for i, (p, name) in enumerate(tested):
        running = max(running, min(1.0, (m - i) * p))
        out[name] = running
    return out


def n_min(m: int) -> int:
    return next(n for n in range(1, 64) if 2 * 0.5 ** n < RULE["alpha"] / m)


def interval(values, occurs: bool):
    if len(values) < 2:
        return [float("nan")] * 2
    v = np.asarray(values, float)
    stat = np.mean if occurs else np.median
    draws = stat(
        v[np.random.default_rng(RULE["bootstrap_seed"]).integers(0, len(v), (RULE["bootstrap_resamples"], len(v)))],
        axis=1,
    )
    return [float(np.quantile(draws, 0.025)), float(np.quantile(draws, 0.975))]


def word(p_corrected, k, against, defined, band, null, low, high, m):
    if not math.isnan(p_corrected) and p_corrected < RULE["alpha"] and k != against:
        return "reproduced" if k > against else "contradicted"
    if defined < n_min(m):
        return "inconclusive (too few seeds)"
    if band is not None and null - band <= low and high <= null + band:
        return "no effect"
    return "inconclusive"


@pytest.mark.parametrize("results", [FOLDER / "results.json", FOLDER / "exploratory" / "results.json"],
                         ids=["confirmatory", "exploratory"])
def test_every_row_recomputes_from_its_per_seed_effects(results):
    result = json.loads(results.read_text())
    assert result["addendum_sha256"] == (FOLDER / "addendum.sha256").read_text().split()[0]
    rows = {r["name"]: r for r in result["claims"]}
    assert set(rows) == {c["name"] for c in PLAN["claims"]}
    assert all(r["verdict"] != "not tested" for r in rows.values())  # the addendum measures the last one
    spec = {c["name"]: c for c in PLAN["claims"]}
    spec[ADDENDUM["claim"]["name"]] = ADDENDUM["claim"]
    tests = {
        name: sign(effects(r["per_seed"]), spec[name]["direction"], spec[name]["null"]) for name, r in rows.items()
    }
    families = {}
    for name in rows:
        families.setdefault(spec[name]["family"], []).append(name)
    for family, names in families.items():
        m = SIZES[family]
        assert len(names) == m, family  # every registered row is in the table
        adjusted = holm({n: tests[n][3] for n in names}, m)
        for name in names:
            r, (k, against, defined, _) = rows[name], tests[name]
            values = [e for e in effects(r["per_seed"]).values() if e is not None]
            low, high = interval(values, spec[name]["kind"] == "occurs")
            p_corrected = adjusted.get(name, float("nan"))
            assert (r["m"], r["n_min"], r["k"], r["against"], r["defined"]) == (m, n_min(m), k, against, defined), name
            if math.isnan(p_corrected):
                assert math.isnan(num(r["p_corrected"])), name
            else:
                assert r["p_corrected"] == pytest.approx(p_corrected, rel=1e-12), name
            if len(values) >= 2:
                assert [num(x) for x in r["interval"]] == pytest.approx([low, high], rel=1e-12, abs=1e-15), name
            assert r["verdict"] == word(p_corrected, k, against, defined, spec[name]["band"], spec[name]["null"],
                                        low, high, m), name
            # a threshold reading stands in the row's place in its family
            assert bool(r.get("readings")) == bool(spec[name].get("labels")), name
            for t, reading in (r.get("readings") or {}).items():
                tk, tag, tdef, tp = sign(effects(reading["per_seed"]), spec[name]["direction"], spec[name]["null"])
                tadj = holm({**{n: tests[n][3] for n in names if n != name}, name: tp}, m).get(name, float("nan"))
                tv = [e for e in effects(reading["per_seed"]).values() if e is not None]
                tlow, thigh = interval(tv, False)
                assert reading["verdict"] == word(tadj, tk, tag, tdef, spec[name]["band"], spec[name]["null"], tlow,
                                                  thigh, m), (name, t)
