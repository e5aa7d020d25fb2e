"""The study flow, for any model (docs/studies.md): a registered plan loaded and checked, every row decided look by
look by the one rule of `tt_jax.study.decision`, and the tables and forest rows of the decision. Model-free: all
a model adds comes from its study plug (`design.plug`, docs/extending.md), passed in as `plug`:

- `paper_claims()` {name: registered spec} and `MEASURES` {name: (text, value of a seed's view)}: the catalogs;
- `check(study, plan)`: what the model checks of a plan beyond `design.check_plan` (its labels, its sampling);
- `view(numbers, plan)`: a measured seed as its claims and measures read it; `claim(name, view)`: a paper
  claim's per-seed record, {"effect": ..., ...}; `claim_text` and `measure_text`: their words with the plan's values.

- A **paper claim** row decides one claim of the model's registered catalog on the seeds of one arm, as that
  catalog's study decides it: the sign test across seeds, the claim's registered direction, null and band.
- A **comparison** row compares one per-seed measure between the seeds of arm X and arm Y (independent samples):
  the two-sided rank test and the Hodges-Lehmann shift X - Y with its interval, read against the row's band.
Holm corrects within each of the plan's families; n_min follows from the family's registered size.

A plan may be a registered **catalog** (the confirmatory plan: claims with sections, families and seed sets),
read at one of its sets (`catalog_design`): a paper-claim row on the study's one arm for each claim in a family,
a "not tested" row for each in none, and a registered addendum's claim in its own family, measured by the plug's
`measure_addendum` (`with_addendum`). A row that asks for them is read again at each of the plug's `readings`
(the turn-taking model's other label thresholds), each reading decided in the row's place in its family.

A study may record deviations from its registered plan (`deviations.json` beside it, each one also written under
"Deviations from the plan" in its preregistration.md): a change of the rule's fields, read over the registered
rule after the plan's hash is checked. Every row is then decided under both rules; a deviation that
`keeps_registered` lets a word stand only where the registered rule gives the same word, so it can only undecide.
"""

from __future__ import annotations

import json
import math

import numpy as np

from tt_jax.config import ConfigError
from tt_jax.study import decision, design, sequential
from tt_jax.study import plan as registry
from tt_jax.study.common import cell, fmt
from tt_jax.study.words import Word


# --- the plan -------------------------------------------------------------------------------------------------

def load_plan(study: design.Study, plug) -> dict:
    """The study's plan, after checking it is the registered one (plan.sha256) and that it fits the study and
    the catalogs; with the study's arms and generations in it where the plan takes them from study.yaml. A
    catalog plan (study.yaml's `catalog`) is read as rows of the study's one arm (`catalog_design`), with the
    claim its registered addendum adds (`with_addendum`)."""
    plan, have = registry.registered(study.plan, "plan", study.plan)
    plan = catalog_design(study, plan) if study.plan_set else with_design(study, plan)
    plan["sha256"] = have
    if study.addendum is not None:
        plan = with_addendum(plan, registry.load_addendum(study.addendum, plan, study.addendum),
                             arm=study.arms[0].name)
    check(study, plan, plug)
    return with_deviations(study, plan)


NOT_TESTED = "not tested"  # a row's kind for a claim a plan registers and leaves undecided (no family)


def catalog_design(study: design.Study, plan: dict) -> dict:
    """A catalog plan (the confirmatory plan: each claim with its section, family, direction, null and band; its
    seed sets by name) as the flow reads any plan: a paper-claim row on the study's one arm for each claim in a
    family, read at every one of the model's readings where the claim reads labels, and a "not tested" row for
    each claim in none; the seeds and generations those of the set study.yaml names (`catalog.set`)."""
    where, name = study.plan, study.plan_set
    sets = plan.get("seeds")
    if not isinstance(sets, dict) or not isinstance(sets.get(name), list):
        named = sorted(k for k, v in (sets or {}).items() if isinstance(v, list)) if isinstance(sets, dict) else []
        raise ConfigError(f"{where}: no seed set {name!r} (the plan's sets: {', '.join(named) or 'none'}); "
                          f"catalog.set in {study.folder / design.STUDY_FILE} names one")
    if len(study.arms) != 1:
        raise ConfigError(f"{study.folder / design.STUDY_FILE}: a catalog plan decides one seed set, one arm; the "
                          f"study has {len(study.arms)}")
    arm = study.arms[0]
    if sorted(sets[name]) != sorted(arm.seeds):
        raise ConfigError(f"{where}: the plan's {name} set is seeds {design.span(sets[name])}, the study runs "
                          f"{design.span(arm.seeds)}; the study's seeds must be the plan's")
    if sets.get("generations") != study.generations:
        raise ConfigError(f"{where}: the plan registers {sets.get('generations')} generations, "
                          f"{study.folder / design.STUDY_FILE} asks for {study.generations}")
    rows = [dict(name=c["name"], kind="paper", family=c["family"], claim=c["name"], arm=arm.name,
                 readings=bool(c.get("labels"))) if c["family"] is not None else
            dict(name=c["name"], kind=NOT_TESTED, family=None) for c in plan["claims"]]
    return dict(plan, claims=rows, registered_claims=plan["claims"],
                arms={arm.name: dict(seeds=list(arm.seeds), config=arm.config)}, generations=study.generations)


def with_addendum(plan: dict, addendum: dict, *, arm: str) -> dict:
    """`plan` with a registered addendum (tt_jax.study.plan.load_addendum: its hash, the plan it adds to): the
    untested claim it measures becomes a paper-claim row on `arm` in the addendum's own family, each seed
    measured by the plug's `measure_addendum`."""
    spec = addendum["claim"]
    rows = [dict(name=r["name"], kind="paper", family=spec["family"], claim=spec["name"], arm=arm,
                 registered="addendum") if r["name"] == spec["name"] else r for r in plan["claims"]]
    # its family is listed so that the rows' check finds it; the addendum registers no role for it, and nothing
    # the rule decides reads one (Holm and n_min read a family's size)
    return dict(plan, claims=rows, addendum=addendum, families={**plan["families"], spec["family"]: "secondary"})


def catalog_of(plan: dict, plug) -> dict:
    """The paper claims a plan's rows may name, by name: a catalog plan's own registered claims that the model
    measures, with its addendum's; any other plan, the model's registered catalog (`plug.paper_claims()`)."""
    measured = plug.paper_claims()
    if "registered_claims" not in plan:
        return measured
    own = {c["name"]: c for c in plan["registered_claims"] if c["name"] in measured}
    if "addendum" in plan:
        own[plan["addendum"]["claim"]["name"]] = plan["addendum"]["claim"]
    return own


DEVIATIONS_FILE = "deviations.json"


def with_deviations(study: design.Study, plan: dict) -> dict:
    """`plan` with the deviations the study records (module docstring) applied: `rule` the rule decided by, and,
    where any deviation changes it, `registered_rule` the registered one and `deviations` the records."""
    where = study.folder / DEVIATIONS_FILE
    if not where.is_file():
        return plan
    try:
        records = json.loads(where.read_text())["deviations"]
        if not isinstance(records, list) or not all(isinstance(d, dict) and isinstance(d.get("rule", {}), dict)
                                                    for d in records):
            raise TypeError("not a list of records")
    except (ValueError, KeyError, TypeError) as err:
        raise ConfigError(f"{where}: not a deviations record ({err}); it is {{\"deviations\": [{{\"number\": 1, "
                          f"\"date\": ..., \"text\": ..., \"rule\": {{...}}, \"keeps_registered\": true}}]}}: "
                          f"restore it with git") from None
    rule = plan["rule"]
    for d in records:
        rule = _merged(rule, d.get("rule", {}))
    try:
        decision.NoEffect.of(rule)
    except ValueError as err:
        raise ConfigError(f"{where}: {err}") from None
    if rule == plan["rule"]:
        return dict(plan, deviations=records)
    return dict(plan, rule=rule, registered_rule=plan["rule"], deviations=records)


def _merged(base: dict, change: dict) -> dict:
    out = dict(base)
    for key, value in change.items():
        out[key] = _merged(base.get(key, {}), value) if isinstance(value, dict) else value
    return out


def with_design(study: design.Study, plan: dict) -> dict:
    """`plan` with the study's arms, seeds and generations, where it takes them from study.yaml (a plan written
    by new_study.py); a self-contained plan as it is (check_plan compares its copy with the study)."""
    if "arms" in plan or "generations" in plan:
        return plan
    return dict(plan, arms={a.name: dict(seeds=list(a.seeds), config=a.config) for a in study.arms},
                generations=study.generations)


def check(study: design.Study, plan: dict, plug) -> None:
    """Everything `tt-jax register` checks of a plan before it hashes it: its schema and cross-references against
    the model's catalogs (`design.check_plan`), then what the model checks itself (`plug.check`)."""
    design.check_plan(study, plan, catalog_of(plan, plug), plug.MEASURES)
    plug.check(study, plan)


def value(x) -> float | None:
    """A measure's per-seed value as a row holds it: None where undefined (None or nan)."""
    return None if x is None or (isinstance(x, float) and math.isnan(x)) else float(x)


# --- across seeds ---------------------------------------------------------------------------------------------

def analyse(study: design.Study, plan: dict, measured: dict, *, plug) -> dict:
    """Every claim of the plan over `measured` ({seed: measure's numbers}), look by look (tt_jax.study.sequential;
    a plan without looks has one, at every seed): each look's rows on the first n_k seeds of each arm at the look's
    alpha, until every row is decided, the last look is reached, or the next look's seeds are not all measured
    (then the study waits for them). A row decided at a look keeps that look's numbers and word."""
    seq = design.looks(study, plan)
    available = min(_leading(a.seeds, measured) for a in study.arms)
    if available < seq["looks"][0]:
        first = sorted(s for a in study.arms for s in a.seeds[:seq["looks"][0]] if s not in measured)
        raise ConfigError(f"seeds {design.span(first)} of {study.folder} are not measured; measure the first look's "
                          f"seeds first")
    if "addendum" in plan:
        lacking = sorted(s for s, d in measured.items() if "addendum" not in d)
        if lacking:
            raise ConfigError(f"seeds {design.span(lacking)} of {study.folder} lack the addendum's measure; measure "
                              f"them under the addendum ({study.addendum})")
    views = {s: plug.view(d, plan) for s, d in sorted(measured.items())}
    readings = None
    if any(spec.get("readings") for spec in plan["claims"]):  # the model's other readings of each seed
        readings = {label: {s: plug.view(d, other) for s, d in sorted(measured.items())}
                    for label, other in plug.readings(plan).items()}
    by_look = {}

    def decide_at(k: int, n: int) -> dict:
        by_look[k] = with_registered(study, plan, views=views, n=n, alpha=seq["alphas"][k - 1], plug=plug,
                                     readings=readings)
        return {r["name"]: r["verdict"] for r in by_look[k]}

    reached = sequential.walk(seq["looks"], available, decide_at)
    last = reached[-1]
    rows = []
    for i, r in enumerate(by_look[last["look"]]):
        k = last["decided"].get(r["name"])
        rows.append(dict(by_look[k][i] if k else r, decided_at_look=k))
    complete = len(last["decided"]) == len(rows) or last["look"] == len(seq["looks"])
    undecided = len(rows) - len(last["decided"])
    status = ("decided" if not undecided else
              f"final: the last look is reached, {undecided} of {len(rows)} rows undecided" if complete else
              f"waiting for look {last['look'] + 1} ({seq['looks'][last['look']]} seeds an arm): undecided rows "
              f"remain")
    looks = [dict(look=x["look"], seeds=x["seeds"], alpha=seq["alphas"][x["look"] - 1], words=x["words"])
             for x in reached]
    deviated = {}
    if "registered_rule" in plan:
        no_effect = decision.NoEffect.of(plan["rule"])
        for x in looks:
            x.update(registered_words={r["name"]: r["registered_verdict"] for r in by_look[x["look"]]},
                     interval_confidence=no_effect.confidence(x["alpha"]))
        deviated = dict(deviations=plan["deviations"], rule_decided_by=plan["rule"])
    if "addendum" in plan:
        deviated["addendum_sha256"] = plan["addendum"]["sha256"]
    if readings:
        deviated["readings"] = plug.READINGS
    decided = iter(rows)  # the untested rows among them, in the plan's order
    rows = [untested_row(spec, plan) if spec["kind"] == NOT_TESTED else next(decided) for spec in plan["claims"]]
    return dict(study=study.recorded, plan_sha256=plan["sha256"],
                arms={a.name: list(a.seeds[:last["seeds"]]) for a in study.arms},
                looks=looks, planned_looks=seq["looks"], spending=seq["spending"], status=status,
                stop=complete, claims=rows, **deviated)


def _leading(seeds, measured) -> int:
    """How many of `seeds`, in the order the arm lists them, are measured before the first that is not."""
    n = 0
    for s in seeds:
        if s not in measured:
            break
        n += 1
    return n


def with_registered(study: design.Study, plan: dict, *, views: dict, n: int, alpha: float,
                    plug, readings: dict | None = None) -> list[dict]:
    """`look_rows` under the rule decided by, and, where a deviation changed the rule, under the registered one
    too: each row with `registered_verdict` and `registered_interval`, and, where a deviation keeps the registered
    rule, a decided word that the registered rule does not give turned "inconclusive" (module docstring)."""
    rows = look_rows(study, plan, views=views, n=n, alpha=alpha, rule=plan["rule"], plug=plug, readings=readings)
    if "registered_rule" not in plan:
        return rows
    keeps = any(d.get("keeps_registered") for d in plan["deviations"])
    out = []
    for r, g in zip(rows, look_rows(study, plan, views=views, n=n, alpha=alpha,
                                     rule=plan["registered_rule"], plug=plug, readings=readings)):
        r = dict(r, registered_verdict=g["verdict"], registered_interval=g["interval"],
                 registered_interval_confidence=g.get("interval_confidence", decision.REGISTERED_CONFIDENCE),
                 registered_interval_method=g.get("interval_method", "bootstrap"))
        word = kept_word(r["verdict"], g["verdict"], keeps=keeps)
        if word != r["verdict"]:
            r.update(verdict=word, reason=f"the corrected rule says {r['verdict']}, the registered rule "
                                          f"{g['verdict']}; the deviation keeps both")
        out.append(r)
    return out


def kept_word(corrected: str, registered: str, *, keeps: bool) -> str:
    """A row's word under a deviation: the corrected rule's, except that a deviation that keeps the registered
    rule lets a decided word stand only where the registered rule gives it too (else "inconclusive")."""
    if keeps and corrected in sequential.DECIDED and registered != corrected:
        return Word.INCONCLUSIVE
    return corrected


def look_rows(study: design.Study, plan: dict, *, views: dict, n: int, alpha: float, rule: dict | None = None,
              plug, readings: dict | None = None) -> list[dict]:
    """Every decided row of the plan on the first n seeds of each arm, decided at `alpha` by `rule` (the plan's);
    a row that asks for them (`readings`) read again at each of the model's readings ({label: views}, as
    `plug.readings` names them), each decided in the row's place in its family (decision.decide_in_place_of)."""
    rule = plan["rule"] if rule is None else rule
    no_effect = decision.NoEffect.of(rule)
    confidence = no_effect.confidence(alpha)
    catalog = catalog_of(plan, plug)
    own = "registered_claims" in plan  # a catalog plan's rows keep their claims' sections

    def build(spec, views):
        if spec["kind"] == "paper":
            return paper_row(spec, catalog[spec["claim"]], study.arm(spec["arm"]).seeds[:n], views=views, plan=plan,
                             rule=rule, confidence=confidence, plug=plug, section=own)
        return comparison_row(spec, study, views=views, n=n, plan=plan, rule=rule, no_effect=no_effect,
                              confidence=confidence, plug=plug)

    specs = [spec for spec in plan["claims"] if spec["kind"] != NOT_TESTED]
    options = dict(undefined_word=Word.UNDEFINED in rule.get("words", {}), edges=no_effect.edges_inside)
    decided = [dict(r, look_seeds=n, alpha=alpha)
               for r in decision.decide([build(spec, views) for spec in specs], alpha, **options)]
    for r, spec in zip(decided, specs):
        if spec.get("readings") and readings:
            family = [x for x in decided if x["family"] == r["family"]]
            at = {label: decision.decide_in_place_of(build(spec, other), family, r["name"], alpha, **options)
                  for label, other in readings.items()}
            r["readings"] = {label: {k: x[k] for k in READING_KEYS} for label, x in at.items()}
            r["reading_dependent"] = any(x["verdict"] != r["verdict"] for x in at.values())
    if no_effect != decision.NoEffect(alpha=rule["alpha"]):  # the registered plans' rows keep their fields
        decided = [dict(r, interval_confidence=confidence, interval_method=no_effect.interval_method
                        if r["kind"] == "comparison" else "bootstrap") for r in decided]
    return [dict(r, reason=reason(r)) for r in decided]


# what a row keeps of each of its readings
READING_KEYS = ("k", "against", "ties", "n", "defined", "summary", "interval", "p", "p_corrected", "verdict",
                "per_seed")


def paper_row(spec: dict, registered: dict, seeds, *, views: dict, plan: dict, rule: dict, confidence: float, plug,
              section: bool) -> dict:
    """A paper-claim row on `seeds`: each seed's record by the plug (`claim`, or `addendum_claim` for the claim a
    registered addendum adds) and the sign test's numbers across them, by the claim's registered direction, null
    and band."""
    added = spec.get("registered") == "addendum"
    per_seed = {s: plug.addendum_claim(views[s]) if added else plug.claim(spec["claim"], views[s]) for s in seeds}
    effects = {s: v["effect"] for s, v in per_seed.items()}
    row = dict(name=spec["name"], kind="paper", claim=spec["claim"], arm=spec["arm"], family=spec["family"],
               paper=registered["paper"], measure=registered["measure"], claim_kind=registered["kind"],
               direction=registered["direction"], null=registered["null"], band=registered["band"],
               measure_text=plug.claim_text(spec["claim"], plan, registered["measure"]), per_seed=per_seed,
               measured=len(effects),
               **decision.summarise(effects, registered["direction"], null=registered["null"],
                                    kind=registered["kind"], seed=rule["bootstrap_seed"],
                                    resamples=rule["bootstrap_resamples"], confidence=confidence))
    if section and "section" in registered:
        row["section"] = registered["section"]
    if added:
        row.update(registered="addendum", **plug.addendum_fields(per_seed))
    return row


def comparison_row(spec: dict, study: design.Study, *, views: dict, n: int, plan: dict, rule: dict,
                   no_effect, confidence: float, plug) -> dict:
    """A comparison row: the per-seed measure of arm X against arm Y on the first n seeds of each, the rank
    test and the Hodges-Lehmann shift X - Y with its interval."""
    x, y = (study.arm(a) for a in spec["arms"])
    of = plug.MEASURES[spec["measure"]][1]
    per_arm = {a.name: {s: value(of(views[s])) for s in a.seeds[:n]} for a in (x, y)}
    return dict(name=spec["name"], kind="comparison", measure=spec["measure"],
                measure_text=plug.measure_text(spec["measure"], plan), arms=[x.name, y.name], family=spec["family"],
                hypothesis=spec.get("hypothesis", ""), direction=spec["direction"], null=0.0,
                band=spec["band"], per_arm=per_arm, measured=min(len(v) for v in per_arm.values()),
                **decision.summarise_shift(per_arm[x.name], per_arm[y.name], direction=spec["direction"],
                                           seed=rule["bootstrap_seed"], resamples=rule["bootstrap_resamples"],
                                           interval_method=no_effect.interval_method, confidence=confidence))


def untested_row(spec: dict, plan: dict) -> dict:
    """A claim the plan registers and leaves undecided, as the tables list it."""
    registered = next((c for c in plan.get("registered_claims", []) if c["name"] == spec["name"]), {})
    return dict(name=spec["name"], kind=NOT_TESTED, family=None, paper=registered.get("paper", ""),
                measure=registered.get("measure", ""), **({"section": registered["section"]} if "section" in
                                                          registered else {}), per_seed={}, verdict=Word.NOT_TESTED)


def reason(row: dict) -> str:
    """Why an inconclusive row is so, in words with its numbers ("undefined on 4 of 8 seeds of noise_0.05"); ""
    for a decided row."""
    if row["verdict"] not in (Word.INCONCLUSIVE, Word.TOO_FEW, Word.UNDEFINED):
        return ""
    if row["kind"] == "comparison":
        counts = [(arm, sum(v is None for v in values.values()), len(values)) for arm, values in row["per_arm"].items()]
    else:
        counts = [(row["arm"], row["measured"] - row["defined"], row["measured"])]
    parts = [f"undefined on {k} of {n} seeds of {arm}" if k else f"defined on all {n} seeds of {arm}"
             for arm, k, n in counts]
    if row["verdict"] == Word.INCONCLUSIVE:
        return f"the seeds point both ways, or the interval is wider than the band ({'; '.join(parts)})"
    return f"n_min {row['n_min']} at alpha {row['alpha']:.3g}; " + "; ".join(parts)


# --- the tables ----------------------------------------------------------------------------------------------

def decided_rows(result: dict) -> list[dict]:
    """The rows the rule decided (every row but a plan's untested claims)."""
    return [r for r in result["claims"] if r["kind"] != NOT_TESTED]


LEVEL_HEADER = "interval at the look's level"


def interval_words(row: dict) -> tuple[str, str]:
    """What the tables say of a row's intervals beyond the registered plans' 95 % one: the level and method of
    the interval it was decided by ("96.86 %, moses"), and under a deviation the registered rule's word with its
    own interval; each "" where the row has none."""
    level = (f"{100 * row['interval_confidence']:.4g} %, {row['interval_method']}" if "interval_confidence" in row
             else "")
    registered = ""
    if "registered_verdict" in row:
        low, high = row["registered_interval"]
        registered = (f"the registered rule: {row['registered_verdict']} ({row['registered_interval_method']} "
                      f"[{fmt(low)}, {fmt(high)}] at {100 * row['registered_interval_confidence']:.4g} %)")
    return level, registered


def markdown_table(result: dict) -> str:
    """One row a claim: what it says, the effect with its interval, the seeds (n and n_min), the corrected p, the
    look that decided it and the word, with the reason where it is inconclusive."""
    levels = any("interval_confidence" in r for r in result["claims"])
    lines = [
        f"| family | claim | what | effect [{LEVEL_HEADER if levels else '95 % interval'}] | seeds (n; n_min) | "
        f"p (Holm, family) | look | verdict |",
        "|" + "---|" * 8,
    ]
    for r in result["claims"]:
        if r["kind"] == NOT_TESTED:
            what = cell(f"{r['paper']} ({r['measure']})")
            lines.append(f"| — | `{r['name']}` | {what} | — | — | — | — | **{Word.NOT_TESTED}** |")
            continue
        low, high = r["interval"]
        level, registered = interval_words(r)
        level = f" ({level})" if level else ""
        registered = f"; {registered}" if registered else ""
        if r["kind"] == "paper":
            what = f"paper claim `{r['claim']}` on arm {r['arm']}: {r['paper']} ({r.get('measure_text', r['measure'])})"
            seeds = (f"{r['k']} of {r['n']} ({r['ties']} ties; {len(r['undefined'])} undefined); n = "
                     f"{r['defined']}; n_min {r['n_min']}")
        else:
            side = "above" if r["direction"] > 0 else "below"
            what = (
                f"`{r['measure']}` of {r['arms'][0]} {side} {r['arms'][1]} (band ±{r['band']:g}): {r['measure_text']}"
            )
            seeds = f"{r['defined_x']} and {r['defined_y']} defined ({r['method']}); n_min {r['n_min']}"
        look = r.get("decided_at_look")
        look_text = (f"{look} ({r['look_seeds']} an arm)" if look else
                     f"not decided, final ({r['look_seeds']} an arm)" if result["stop"] else
                     f"none yet ({r['look_seeds']} an arm)")
        verdict = f"**{r['verdict']}**" + (f": {r['reason']}" if r.get("reason") else "") + registered
        if r.get("readings"):  # the word at the model's other readings, and whether one differs
            named = result["readings"]
            verdict += (f", {named['dependent']}" if r["reading_dependent"] else "") + (
                f" ({named['label']} " + ", ".join(f"{t}: {v['verdict']}" for t, v in r["readings"].items()) + ")")
        lines.append(f"| {r['family']} | `{r['name']}` | {cell(what)} | {r['summary_of']} {fmt(r['summary'])} "
                     f"[{fmt(low)}, {fmt(high)}]{level} | {seeds} | {fmt(r['p_corrected'], 2)} (m = {r['m']}) | "
                     f"{look_text} | {cell(verdict)} |")
    return "\n".join(lines)


def per_seed_table(result: dict) -> str:
    """Each seed's value per claim (a paper claim's effect, a comparison's measure), by arm."""
    lines = ["| claim | arm | " + "seed values |", "|---|---|---|"]
    for r in decided_rows(result):
        if r["kind"] == "paper":
            groups = {r["arm"]: {s: v["effect"] for s, v in r["per_seed"].items()}}
        else:
            groups = r["per_arm"]
        for arm, values in groups.items():
            text = ", ".join(f"{s}: {fmt(v)}" for s, v in sorted(values.items(), key=lambda kv: int(kv[0])))
            lines.append(f"| `{r['name']}` | {arm} | {text} |")
    return "\n".join(lines)


def forest_rows(result: dict) -> list[dict]:
    """The rows as the forest plot draws them: per-seed points, the summary with its interval, band, word."""
    out = []
    for r in decided_rows(result):
        if r["kind"] == "paper":
            points = {r["arm"]: [v["effect"] for v in r["per_seed"].values()]}
            label = f"{r['claim']} on {r['arm']}"
        else:
            x, y = r["arms"]
            centre = np.median([v for v in r["per_arm"][y].values() if v is not None]) \
                if any(v is not None for v in r["per_arm"][y].values()) else float("nan")
            points = {f"{a} - median({y})": [None if v is None else v - centre for v in r["per_arm"][a].values()]
                      for a in (x, y)}
            label = f"{r['measure']}: {x} - {y}"
        unit = ("effect" if r["kind"] == "paper" else f"shift of {r['measure']}") + f" ({r['summary_of']})"
        if "interval_confidence" in r:  # say which interval decided, where it is not the registered 95 % one
            unit += f"; bar: its {100 * r['interval_confidence']:.4g} % {r['interval_method']} interval"
        if r["kind"] == "comparison":
            unit += f"\na dot: one seed's {r['measure']} minus the median of {r['arms'][1]}"
        n = (f"n = {r['defined']}, n_min {r['n_min']}" if r["kind"] == "paper" else
             f"n = {r['defined_x']} and {r['defined_y']}, n_min {r['n_min']}")
        empty = None
        if not any(v is not None and not (isinstance(v, float) and math.isnan(v))
                   for values in points.values() for v in values):
            empty = r.get("reason") or "no seed defined"
        out.append(dict(family=r["family"], label=label, points=points, summary=r["summary"],
                        interval=r["interval"], null=r["null"], band=r["band"], verdict=r["verdict"],
                        summary_of=r["summary_of"], unit=unit, n=n, empty=empty))
    return out
