"""The turn-taking model's study plug: everything model-specific that the study flow (`tt-jax new-study`,
`register`, `study`, `study run`'s workflow) asks of a model, found through `tt_jax.tasks.study_plug` by the task
of the study's arms. A model becomes studyable by a module `<its package>.study.plug` with these names
(docs/extending.md)."""

from __future__ import annotations

from tt_jax.turn_taking.study import confirmatory, confirmatory_measure, page as _page, power_table, rows, template

# the catalogs: the registered paper claims (their plan file) and the per-seed measures a comparison can name
CATALOG = rows.CATALOG
MEASURES = rows.MEASURES
paper_claims = rows.paper_claims

# a plan: loaded against its hash (with the study's design and deviations), checked before it is registered
load_plan = rows.load_plan
with_design = rows.with_design
check = rows.check

# a seed measured for what the rows need (needs -> one of LEVELS), the rows decided, the tables and the page
needs = power_table.needs
LEVELS = confirmatory_measure.LEVELS
measure = rows.measure
analyse = rows.analyse
markdown_table = rows.markdown_table
per_seed_table = rows.per_seed_table
forest_rows = rows.forest_rows
page = _page.page

# registration: the power table and its text; new-study: the plan template
power = power_table.table
power_text = power_table.text
plan_template = template.plan
export_options = template.export_options
HYPOTHESIS_PLACEHOLDER = template.HYPOTHESIS_PLACEHOLDER


def used_seeds() -> dict:
    """{set name: seeds} that the model's committed studies used (the confirmatory catalog's sets), which a new
    study of this model may not reuse unseen."""
    return {name: seeds for name, seeds in confirmatory.load_plan(CATALOG)["seeds"].items()
            if isinstance(seeds, list)}
