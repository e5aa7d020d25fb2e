"""What a study of the turn-taking model decides (docs/studies.md): the catalogs a study's plan may name, a seed's
measurement, its view and the texts of its rows, as the model-free flow (`tt_jax.study.flow`) asks for them.

A paper claim row reads the registered catalog (the confirmatory plan's claims, measured by `confirmatory.CLAIMS`)
at the primary label threshold, exactly as the confirmatory study does.
"""

from __future__ import annotations

from tt_jax import data
from tt_jax.config import ConfigError
from tt_jax.study import design
from tt_jax.turn_taking.analysis import attractors
from tt_jax.turn_taking.study import confirmatory, timing
from tt_jax.turn_taking.study.confirmatory_measure import measure_seed

TT = confirmatory.TT
# the registered catalog of paper claims: the confirmatory plan with its hash, shipped in the package
# (tt_jax/data: links to docs/results/confirmatory), so that a study anywhere, or a wheel, finds it
CATALOG = data.path("confirmatory_plan.json")


def paper_claims() -> dict:
    """The registered catalog of paper claims: every claim of the confirmatory plan that has a measure, by name,
    with its registered spec (kind, direction, null, band, whether it reads labels)."""
    plan = confirmatory.load_plan(CATALOG)
    return {c["name"]: c for c in plan["claims"] if c["name"] in confirmatory.CLAIMS}


def _history(key):
    return lambda view: view.data["history"][key]


def _established(view):
    return view.data["history"]["established_generation"]


def _final_fitness(view):
    final = view.data["final"]
    return (final["best_fitness_a"] + final["best_fitness_b"]) / 2


def _regular_fraction(view):
    labels = [lab for lab in view.labels.values() if lab in TT]
    return labels.count("regular") / len(labels) if labels else None


def _claim_effect(name):
    return lambda view: confirmatory.CLAIMS[name](view)["effect"]


# name: (what it is, per-seed value of a seed's view at the primary threshold; None or nan where undefined)
MEASURES = {
    "established_generation": ("the first generation at which the 50-generation running mean of the best pair's "
                               "noisy turn performance (metrics.jsonl) reaches 0.5; undefined where it never does",
                               _established),
    "turn_taking_fraction": ("the fraction of the last generations (the plan's measures.evolves_last) whose best "
                             "pair takes turns in the evolution's own noisy games (metrics.jsonl)",
                             _history("evolves_fraction")),
    "final_best_fitness": ("the mean of the two populations' best fitness at the last generation (metrics.jsonl)",
                           _final_fitness),
    "regular_fraction": ("the fraction labelled regular among the turn-taking (regular or chaotic) densely sampled "
                         "best pairs, at the primary threshold; undefined where none takes turns", _regular_fraction),
    **{f"claim:{name}": (f"the per-seed effect of the paper claim {name} (the confirmatory plan's measure)",
                         _claim_effect(name)) for name in confirmatory.CLAIMS},
}


# --- the plan -------------------------------------------------------------------------------------------------

def check(study: design.Study, plan: dict) -> None:
    """What this model checks of a plan beyond `design.check_plan`: the sampling and labels its measurement reads,
    against this model's code (confirmatory.check_labels)."""
    for key, held in (("sampling", plan), ("labels", plan), ("min_pairs", plan["rule"])):
        if key not in held:
            raise ConfigError(f"{study.plan}: a turn-taking plan holds {'' if held is plan else 'rule.'}{key} "
                              f"(docs/studies.md, plan.json field by field)")
    confirmatory.check_labels(plan["labels"], study.plan)


# --- a seed ---------------------------------------------------------------------------------------------------

def measure(run, plan: dict, bar=None) -> dict:
    """A seed's numbers: the confirmatory measurement under the study's plan, for only what its rows need
    (timing.needs: a study of history measures replays no game), and its last generation's fitness."""
    numbers = measure_seed(run, plan, bar, timing.needs(plan))
    h = run.history()
    numbers["final"] = dict(generation=int(h["generation"][-1]), best_fitness_a=float(h["best_fitness_a"][-1]),
                            best_fitness_b=float(h["best_fitness_b"][-1]))
    return numbers


def describe(numbers: dict) -> str:
    """What a measured seed rests on, as the reuse cache reports it."""
    return f"{len(numbers['dense'])} dense and {len(numbers['base'])} base pairs"


def view(numbers: dict, plan: dict) -> confirmatory.Seed:
    """A measured seed as the claims and measures read it: at the plan's primary label threshold."""
    return confirmatory.Seed(numbers, plan, plan["labels"]["primary_threshold"])


def claim(name: str, seed_view) -> dict:
    """A paper claim's per-seed record ({"effect": ..., and the pairs it rests on})."""
    return confirmatory.CLAIMS[name](seed_view)


def measure_text(name: str, plan: dict) -> str:
    """A measure's description with the plan's own values."""
    m = plan["measures"]
    texts = {
        "established_generation": f"the first generation at which the {m['established_window']}-generation running "
                                  f"mean of the best pair's noisy turn performance (metrics.jsonl) reaches 0.5; "
                                  f"undefined where it never does",
        "turn_taking_fraction": f"the fraction of the last {m['evolves_last']} generations whose best pair takes turns "
                                f"in the evolution's own noisy games (metrics.jsonl)",
    }
    return texts.get(name, MEASURES[name][0])


def claim_text(name: str, plan: dict, registered: str) -> str:
    """A paper claim's measure in the plan's own values, where the catalog's text names the confirmatory ones."""
    m = plan["measures"]
    if name == "turn_taking_evolves":
        return (f"more than half of the last {m['evolves_last']} generations' best pairs take turns in the "
                f"evolution's noisy games")
    if name == "turn_taking_established_late":
        return (f"log10 of the generation the {m['established_window']}-generation running mean of turn performance "
                f"reaches 0.5, against {m['established_reference']}")
    return registered


# --- the readings and the addendum ------------------------------------------------------------------------------

# a row that reads labels is read again at each other label threshold (labels.thresholds), as the tables name it
READINGS = dict(label="λ", dependent="threshold-dependent",
                what="the label thresholds other than the primary one (labels.thresholds)")


def readings(plan: dict) -> dict:
    """{threshold (text): the plan read at it} for each of the plan's label thresholds but the primary one."""
    lab = plan["labels"]
    return {str(t): dict(plan, labels=dict(lab, primary_threshold=t)) for t in lab["thresholds"]
            if t != lab["primary_threshold"]}


ADDENDUM_FOLDER = "attractors"  # RESULTS/attractors/seed<N>.json: a seed measured under the addendum


def measure_addendum(run, plan: dict, addendum: dict) -> dict:
    """A seed's numbers under the addendum (docs/preregistration-addendum.md): its base pairs' attractors."""
    return attractors.measure_seed(run, plan, addendum["measure"])


def describe_addendum(numbers: dict) -> str:
    return f"{len(numbers['pairs'])} base pairs' attractors"


def addendum_claim(seed_view) -> dict:
    """The addendum's claim on a seed: occurs (1) where a base pair has three attractors and noise-driven
    transitions, with the seed's pair counts."""
    return confirmatory.addendum_effect(seed_view.data["addendum"])


def addendum_fields(per_seed: dict) -> dict:
    """What the addendum's row says beside its verdict: how many pairs, and on how many seeds, have each
    attractor structure (the existence reading)."""
    totals = {k: sum(v["pairs"][k] for v in per_seed.values()) for k in next(iter(per_seed.values()))["pairs"]}
    return dict(existence=dict(pairs=totals, seeds={k: sum(v["pairs"][k] > 0 for v in per_seed.values())
                                                    for k in totals if k != "pairs"}))


# --- registration ---------------------------------------------------------------------------------------------

def defined_notes(spec: dict, plan: dict, *, pilot: bool) -> list[str]:
    """Whether the row's measure can be defined at the plan's generations, as far as the plan tells: the running
    mean of turn performance needs its window of generations (`pilot`: whether a pilot's seeds are read too)."""
    measure = spec.get("measure") or spec.get("claim")
    m = plan["measures"]
    if measure not in ("established_generation", "turn_taking_established_late"):
        return []
    if plan["generations"] < m["established_window"]:
        return [f"never defined: {plan['generations']} generations are fewer than the running mean's window "
                f"({m['established_window']})"]
    if pilot:
        return [f"the pilot's seeds that established turn-taking within {plan['generations']} generations are "
                f"defined, the others not"]
    return []


def pilot_value(spec: dict, plan: dict, values: dict) -> dict:
    """A pilot's per-seed values ({seed: value}) as this plan would read them: a run of G generations establishes
    turn-taking before G or never, so a later pilot value is undefined here."""
    if spec.get("measure") != "established_generation":
        return values
    return {s: (v if v is not None and v < plan["generations"] else None) for s, v in values.items()}
