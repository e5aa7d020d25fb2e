# The studies of docs/results.md, as data: the workflow (workflow/Snakefile) reads only this file.
# A study is the runs of one config over some seeds: each seed is evolved (runs/) and exported (exports/,
# committed); a study that names a study folder (`study:`) takes all of that from its study.yaml, and its seeds are
# measured and decided by its registered plan (tt-jax study FOLDER, the one study flow).
# Paths of outputs are relative to the folder snakemake runs in (the repository's root, by default).

# Seeds evolved in one program, one job: several seeds cost less each here (the games: 0.034 s against 0.044 s
# per seed-generation, tt_jax/data/benchmarks/generation_4seeds.json and generation_1seeds.json); on a cluster, 1
# gives a job a seed.
group_size: 4

# false: where a study's export exists (the committed docs/runs/...), start from it; evolve and export run
# only for seeds whose export is missing. true: evolve (resuming a run folder that exists) and export again.
rerun_evolution: false

# false: a study (studies/NAME/study.yaml) runs only once its registration (plan.sha256) is in git history, so
# that the hash was public before any data; true: run it uncommitted all the same (a test, a scratch study).
run_uncommitted: false

# which studies and analyses `snakemake` (the default target) makes
targets:
  studies: [exploratory, confirmatory, one_population, same_genome, pce]
  analyses: [evidence, structures, ghost, reference_figures]

studies:
  exploratory:
    study: studies/exploratory    # seeds 0-7: seeds, generations, runs, exports and the plan from its study.yaml
  confirmatory:
    study: studies/confirmatory   # seeds 8-31, likewise (measured and decided by tt-jax study)
  one_population:
    config: config/models/one_population.json
    seeds: "0-7"
    generations: 10000
    runs: checkpoints/structures/one_population
    exports: docs/runs/structures/one_population
  same_genome:
    config: config/models/same_genome.json
    seeds: "0-7"
    generations: 10000
    runs: checkpoints/structures/same_genome
    exports: docs/runs/structures/same_genome
  pce:
    config: config/models/pce_cs2.json
    seeds: "0-7"
    generations: 2000
    runs: checkpoints/pce
    exports: docs/runs/pce

analyses:
  evidence:          # the exploratory page's measurements (tt-jax evidence)
    studies: [exploratory]
    out: docs/results/evidence
  structures:        # population structures, the run as the unit (tt-jax structures)
    studies: [exploratory, one_population, same_genome]
    out: docs/results/structures
  ghost:             # perceptual crossing: live partner against its recorded ghost (tt-jax pce-ghost)
    studies: [pce]
    shifts: "0,5,20,75"
    ghost: 1
    out: docs/results/pce/ghost_seeds.json
  reference_figures: # the paper's fitness figure on the reference seed (tt-jax figures --only evolution)
    study: exploratory
    seed: 5
    out: docs/results/seed5

# cluster resources per rule (minutes, MB): the SLURM profile reads them; the times measured on the 2-core machine
# (tt_jax/data/benchmarks/: generation_4seeds.json, durations.json)
resources:
  # 4 seeds x 10,000 generations: about 23 minutes here (the games alone)
  evolve: {runtime: 120, mem_mb: 4000, cpus_per_task: 2}
  export: {runtime: 10, mem_mb: 2000, cpus_per_task: 1}
  # a seed: 33-147 s under the plan and 15-67 s under the addendum (the 24 seeds of the verify command; seed 9: 123 s and 15 s)
  measure: {runtime: 60, mem_mb: 8000, cpus_per_task: 2}
  decide: {runtime: 10, mem_mb: 4000, cpus_per_task: 1}
  analysis: {runtime: 120, mem_mb: 8000, cpus_per_task: 2}
