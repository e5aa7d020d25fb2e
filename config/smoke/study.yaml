# The smoke study as a study folder: 2 seeds x 60 generations of the default config, measured and decided by the
# small registered catalog plan beside it (plan.json, at its "confirmatory" set, and its addendum), as the
# confirmatory study is (studies/confirmatory). The workflow's config/smoke.yaml names it; its runs, exports and
# results go to the folder snakemake runs in (--directory DIR).
study: config/smoke
generations: 60
group_size: 2
runs: smoke/runs
exports: smoke/exports
results: smoke/results
export_options: "--best-every 5 --elites-every 10"   # the plan's dense and base steps (the default 10, 100)
layout: flat
catalog:
  plan: config/smoke/plan.json
  set: confirmatory
  addendum: config/smoke/addendum.json
arms:
  default:
    config: ""
    seeds: "0-1"
