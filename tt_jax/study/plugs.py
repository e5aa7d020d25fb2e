"""The one interface a model's study plug meets (docs/extending.md, "A model as a study"): the names the flow
(`flow`, `power_table`, `page`, `schedule`, the commands) asks of it, those it must define and those it may leave
to their defaults. `of(module)` checks a plug's module and fills the defaults in; `tests/test_study_plugs.py`
runs every model's plug through the same contract, as scikit-learn's common test runs every estimator."""

from __future__ import annotations

from tt_jax.config import ConfigError

# what every plug defines: its catalogs, a seed's measurement and view, and the plan it starts from
REQUIRED = {
    "paper_claims": "() -> {claim name: registered spec (kind, direction, null, band, paper, measure)}",
    "MEASURES": "{measure name: (what it is, value of a seed's view: a number, or None / nan where undefined)}",
    "needs": "(plan) -> the level a seed must be measured at for the plan's rows, a key of LEVELS",
    "LEVELS": "{level: the stages a measure at that level runs, for its progress bar}",
    "measure": "(run, plan, bar) -> a seed's numbers (JSON), from its export",
    "view": "(numbers, plan) -> what the claims and measures read of a seed",
    "claim": "(claim name, view) -> {'effect': the seed's effect, or nan where undefined, ...}",
    "plan_template": "(title, generations, families, claims, sequential, document=) -> a complete plan.json",
}

HYPOTHESIS_PLACEHOLDER = "(why X should lie on this side of Y: fill in)"

# what a plug may leave out, and what the flow does then
DEFAULTS = {
    "check": lambda study, plan: None,  # nothing checked beyond design.check_plan
    "describe": lambda numbers: "its numbers",  # what a reused seed file rests on, in words
    "claim_text": lambda name, plan, registered: registered,  # a claim's measure in the plan's own values
    "defined_notes": lambda spec, plan, *, pilot: [],  # when a row's measure can be defined, in words
    "pilot_value": lambda spec, plan, values: values,  # a pilot's per-seed values as this plan reads them
    "CURVES": (("best_fitness", "best fitness (mean of A and B)"),),  # the page's panels: (metrics key, y label)
    "CURVES_ALT": "best fitness by arm",
    "export_options": lambda generations: "",  # tt-jax export's options that keep what the measure reads
    "HYPOTHESIS_PLACEHOLDER": HYPOTHESIS_PLACEHOLDER,
    "used_seeds": lambda: {},  # {what used them, in words: seeds} of the model's committed studies
    "readings": lambda plan: {},  # {label: the plan read another way} at which a row asking for it is read again
    "READINGS": dict(label="reading", dependent="reading-dependent", what="the model's other readings"),
}


class Plug:
    """A model's plug module with the defaults of what it leaves out."""

    def __init__(self, module):
        self.module = module

    def __getattr__(self, name: str):
        if hasattr(self.module, name):
            return getattr(self.module, name)
        if name == "measure_text":  # a measure's words: its catalog text
            return lambda measure, plan: self.module.MEASURES[measure][0]
        if name in DEFAULTS:
            return DEFAULTS[name]
        raise AttributeError(f"{self.module.__name__} has no {name!r}, and the study flow has no default for it")


def of(module) -> Plug:
    """`module` as a plug, after checking it defines every required name (one line naming what is missing)."""
    missing = [name for name in REQUIRED if not hasattr(module, name)]
    if missing:
        raise ConfigError(f"the study plug {module.__name__} lacks {', '.join(missing)} (docs/extending.md, \"A model "
                          f"as a study\": {missing[0]} is {REQUIRED[missing[0]]})")
    return module if isinstance(module, Plug) else Plug(module)
