# The exploratory seeds 0-7 read by the confirmatory study's registered plan (docs/results.md): reported apart from
# the confirmatory seeds 8-31, never pooled. The plan is the registered catalog (tt_jax/data/confirmatory_plan.json)
# at its "exploratory" seed set, with the addendum's claim (docs/preregistration-addendum.md).
# Decide it: tt-jax study studies/exploratory   (reuses the committed per-seed files; docs/studies.md)
study: studies/exploratory
generations: 10000
group_size: 4
runs: checkpoints/exploratory   # run folders (not committed): RUNS/seed<N>
exports: docs/runs              # the committed exports: docs/runs/seed<N>
results: docs/results/confirmatory/exploratory
export_options: ""
layout: flat
catalog:
  plan: tt_jax/data/confirmatory_plan.json
  set: exploratory
  addendum: docs/results/confirmatory/addendum.json
  runs_record_plan: false       # evolved before run manifests carried the plan's hash (the plan is older)
arms:
  default:
    config: ""
    seeds: "0-7"
