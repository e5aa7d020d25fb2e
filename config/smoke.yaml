# The smoke study: the workflow end to end in minutes, from config to a decided table, on 2 seeds x 60
# generations of the default config under a small registered plan (the study folder config/smoke).
# snakemake --configfile config/smoke.yaml --directory DIR   (DIR: where its runs, exports and results go)
group_size: 2
rerun_evolution: false
targets:
  studies: [smoke]
  analyses: []
studies:
  smoke:
    study: config/smoke   # its seeds, generations, runs, exports and plan: config/smoke/study.yaml
