# Snakemake reads this profile whenever it runs workflow/Snakefile without --profile: the local run.
cores: 2
printshellcmds: true
# a job's output is kept only when complete; a failed job is rerun (resuming its run folder) on the next call
keep-going: false
