# The confirmatory study (docs/preregistration.md, docs/results.md): the paper's claims on 24 fresh seeds of the
# default config, decided by the registered plan. Its plan is the registered catalog of paper claims
# (tt_jax/data/confirmatory_plan.json, hashed beside it), read at its "confirmatory" seed set; the addendum
# (docs/preregistration-addendum.md) adds the one claim the plan left untested.
# Decide it: tt-jax study studies/confirmatory   (reuses the committed per-seed files; docs/studies.md)
study: studies/confirmatory
generations: 10000
group_size: 4
runs: checkpoints/confirmatory  # run folders (not committed): RUNS/seed<N>
exports: docs/runs              # the committed exports: docs/runs/seed<N>
results: docs/results/confirmatory
export_options: ""              # tt-jax export's defaults: best pair of every 10th generation, elites of every 100th
layout: flat                    # one arm, no arm folder: the exports the plan names (docs/runs/seed<N>)
catalog:
  plan: tt_jax/data/confirmatory_plan.json
  set: confirmatory
  addendum: docs/results/confirmatory/addendum.json
  # the runs were evolved (December 2026) before a run's manifest carried its plan's hash; the plan's registration
  # is its commit before them (git log -- docs/results/confirmatory/plan.json, its path then)
  runs_record_plan: false
compare:  # comparison.md: each claim's word beside the earlier rule's on seeds 0-7 and the plan's on them
  - {label: "exploratory, earlier rule", results: docs/results/evidence/earlier_rule.json}
  - {label: "exploratory, plan's rule", results: docs/results/confirmatory/exploratory/results.json}
arms:
  default:
    config: ""
    seeds: "8-31"
