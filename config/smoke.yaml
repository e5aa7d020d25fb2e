# The smoke study: the workflow end to end in minutes, from config to a decided table, on 2 seeds x 60
# generations of the default config under a small registered plan (config/smoke/plan.json and its addendum).
# snakemake --configfile config/smoke.yaml --directory DIR   (DIR: where its runs, exports and results go)
group_size: 2
rerun_evolution: false
targets:
  studies: [smoke]
  analyses: []
studies:
  smoke:
    config: ""
    seeds: "0-1"
    generations: 60
    runs: smoke/runs
    exports: smoke/exports
    export_options: "--best-every 5 --elites-every 10"   # the plan's dense and base steps (the default 10, 100)
    plan:
      set: confirmatory
      file: config/smoke/plan.json
      addendum: config/smoke/addendum.json
      results: smoke/results
