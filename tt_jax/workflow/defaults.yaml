# A study's workflow settings where its study.yaml does not set them (tt_jax/workflow/Snakefile reads this first;
# study.yaml, then the command line's --config, go over it). The repository's config/config.yaml sets its own.

# seeds evolved in one program, one job (study.yaml's group_size; the SLURM profile sets 1: a job a seed)
group_size: 4
# false: where a seed's export exists and no evolve job of this workflow made it, start from it
rerun_evolution: false
# false: run a study only once its registration (plan.sha256) is in git history; true: a scratch or test study
run_uncommitted: false

# cluster resources per rule (minutes, MB), which the SLURM profile reads; a study.yaml may set its own
resources:
  evolve: {runtime: 120, mem_mb: 4000, cpus_per_task: 2}
  export: {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  measure: {runtime: 60, mem_mb: 8000, cpus_per_task: 2}
  decide: {runtime: 10, mem_mb: 4000, cpus_per_task: 1}
