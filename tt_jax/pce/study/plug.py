"""The perceptual-crossing model's study plug: what the model-free study flow (`tt_jax.study.flow`, `power_table`,
`page`; `tt-jax new-study`, `register`, `study`, `study run`) asks of a model (docs/extending.md, "A model as a
study"), found through `tt_jax.tasks.study_plug` by the task of the study's arms."""

from __future__ import annotations

from tt_jax.config import ConfigError
from tt_jax.pce.study import claims, timing
from tt_jax.study import template as common_template

# the catalogs: the paradigm's claims and the per-seed measures a comparison can name
MEASURES = claims.MEASURES


def paper_claims() -> dict:
    """The claims of the paradigm's published runs (claims.CLAIMS), by name, with their registered specs."""
    return {name: dict(spec) for name, spec in claims.CLAIMS.items()}


MEASURE_FIELDS = {"ghost_shift": (int, float), "ghost_agent": int, "crossing_performance": (int, float)}


def check(study, plan: dict) -> None:
    """The plan's measures are the ones this model's measurement reads: a shift > 0 of the live agent's start (ring
    units), the ghost agent (0 or 1), and the performance that counts as crossing."""
    m = plan["measures"]
    for key, kind in MEASURE_FIELDS.items():
        if not isinstance(m.get(key), kind) or isinstance(m.get(key), bool):
            raise ConfigError(f"{study.plan}: measures.{key} is missing or not a number (a perceptual-crossing plan "
                              f"holds {', '.join(MEASURE_FIELDS)}; docs/pce.md)")
    if m["ghost_shift"] <= 0:
        raise ConfigError(f"{study.plan}: measures.ghost_shift must be > 0 (at 0 a ghost game is the live game), got "
                          f"{m['ghost_shift']}")
    if m["ghost_agent"] not in (0, 1):
        raise ConfigError(f"{study.plan}: measures.ghost_agent is agent 0 or 1, got {m['ghost_agent']}")


# a seed: measured for what the rows need (needs -> one of LEVELS, the stages each runs), described, viewed
needs = timing.needs
LEVELS = {"history": ("history",), "ghost": ("history", "ghost trials")}


def measure(run, plan: dict, bar=None) -> dict:
    return claims.measure(run, plan, level=needs(plan), bar=bar)


def describe(numbers: dict) -> str:
    g = numbers.get("ghost")
    return "the history" if g is None else f"the history and the best pair's ghost trials (shift {g['shift']:g})"


def view(numbers: dict, plan: dict) -> claims.Seed:
    return claims.Seed(numbers, plan)


def claim(name: str, seed_view) -> dict:
    return claims.CLAIM_EFFECTS[name](seed_view)


def claim_text(name: str, plan: dict, registered: str) -> str:
    return registered.replace("the plan's ghost_shift", f"{plan['measures']['ghost_shift']:g} ring units")


def measure_text(name: str, plan: dict) -> str:
    text = MEASURES[name][0]
    m = plan["measures"]
    return (text.replace("the plan's ghost_shift", f"{m['ghost_shift']:g} ring units")
            .replace("the plan's crossing_performance", f"{m['crossing_performance']:g}"))


# registration
def defined_notes(spec: dict, plan: dict, *, pilot: bool) -> list[str]:
    name = spec.get("measure") or spec.get("claim")
    if name in ("live_above_ghost", "live_minus_ghost"):
        return ["defined on the seeds whose best pair crossed (overlaps its live partner above the crossing floor)"]
    if name == "crossing_generation":
        return [f"defined on the seeds that reach {plan['measures']['crossing_performance']:g} within "
                f"{plan['generations']} generations"]
    return []


def pilot_value(spec: dict, plan: dict, values: dict) -> dict:
    """A pilot's values as this plan reads them: a crossing generation at or past our last is undefined here."""
    if spec.get("measure") != "crossing_generation":
        return values
    return {s: (v if v is not None and v < plan["generations"] else None) for s, v in values.items()}


# the page: each arm's curves, (metrics.jsonl key, y label) a panel
CURVES = (("best_fitness", "best performance (mean of A and B)"), ("pair_mean_trial", "best pair's mean trial"))
CURVES_ALT = "best performance and the best pair's mean trial by arm"

# new-study
def plan_template(title: str, generations: int, families: dict, claims_: list[dict], sequential: dict | None = None,
                  document: str = "") -> dict:
    """A complete plan.json, every field but the rows at its default: the live agent started 20 ring units on (the
    middle of the toolkit's ghost shifts 5, 20, 75), agent 1 the ghost (the toolkit's default), crossing counted
    from a best performance of 0.8 (DISTANCE: a mean distance a fifth of the half ring)."""
    out = dict(title=title, version=1, registered="the date of the commit that adds plan.sha256", document=document,
               measures=dict(ghost_shift=20.0, ghost_agent=1, crossing_performance=0.8),
               rule=common_template.rule(
                   resamples=10000, paper_claims="a paper claim is decided on its arm's seeds by the sign test across "
                   "seeds: the claim's kind, direction, null and band as the model's catalog registers them "
                   "(tt_jax/pce/study/claims.py)"),
               families=families, claims=claims_)
    if sequential is not None:
        out["sequential"] = sequential
    return out


def export_options(generations: int) -> str:
    """tt-jax export's options: every generation's metrics and the last generation's elites are all a seed's
    measure reads (an export always keeps them)."""
    return ""


def used_seeds() -> dict:
    """{what used them: seeds} the model's committed runs used (docs/runs/pce: seeds 0-7), which a new study of
    this model may not reuse unseen."""
    return {"the committed PCE runs (docs/runs/pce, docs/pce.md)": list(range(8))}
