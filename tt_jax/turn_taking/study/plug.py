"""The turn-taking model's study plug: everything model-specific that the model-free study flow (`tt_jax.study.flow`,
`power_table`, `page`; the commands `tt-jax new-study`, `register`, `study` and `study run`'s workflow) asks of a
model, found through `tt_jax.tasks.study_plug` by the task of the study's arms. A model becomes studyable by a
module `<its package>.study.plug` with these names (docs/extending.md; `tests/test_study_plugs.py` checks every
plug against the same contract)."""

from __future__ import annotations

from tt_jax.turn_taking.study.timing import needs  # noqa: F401 (light: the status reads it too)
from tt_jax.turn_taking.study import confirmatory, confirmatory_measure, rows, template

# the catalogs: the registered paper claims and the per-seed measures a comparison can name
CATALOG = rows.CATALOG
MEASURES = rows.MEASURES
paper_claims = rows.paper_claims

# a plan: what the model checks beyond design.check_plan
check = rows.check

# a seed: measured for what the rows need (needs -> one of LEVELS, the stages each runs), described, viewed
LEVELS = confirmatory_measure.LEVELS
measure = rows.measure
describe = rows.describe
view = rows.view
claim = rows.claim
claim_text = rows.claim_text
measure_text = rows.measure_text

# a row's other readings (the label thresholds), and the addendum's claim with its own measure
READINGS = rows.READINGS
readings = rows.readings
ADDENDUM_FOLDER = rows.ADDENDUM_FOLDER
measure_addendum = rows.measure_addendum
describe_addendum = rows.describe_addendum
addendum_claim = rows.addendum_claim
addendum_fields = rows.addendum_fields

# registration: when a measure can be defined, a pilot's value read at our generations
defined_notes = rows.defined_notes
pilot_value = rows.pilot_value

# the page: each arm's curves, (metrics.jsonl key, y label) a panel
CURVES = (("best_fitness", "best fitness (mean of A and B)"),
          ("pair_turn_performance", "best pair's turn performance"))
CURVES_ALT = "fitness and turn performance by arm"

# new-study: the plan template
plan_template = template.plan
export_options = template.export_options
HYPOTHESIS_PLACEHOLDER = template.HYPOTHESIS_PLACEHOLDER


def used_seeds() -> dict:
    """{what used them: seeds} that the model's committed studies used (the confirmatory catalog's sets), which a
    new study of this model may not reuse unseen."""
    return {f"the {name} study (docs/results.md)": seeds
            for name, seeds in confirmatory.load_plan(CATALOG)["seeds"].items() if isinstance(seeds, list)}
