# A SLURM cluster: `tt-jax study run studies/NAME --profile slurm` for a study, `snakemake --profile
# tt_jax/workflow/profiles/slurm` for the repository's workflow (pip install '.[workflow]' installs the
# executor plugin, snakemake-executor-plugin-slurm). One job per rule instance, submitted with sbatch; each
# rule's runtime (minutes), mem_mb and cpus_per_task come from the config's `resources` (a study's: tt_jax/workflow/
# defaults.yaml under its study.yaml; the repository's: config/config.yaml).
# Set your account and partition here or on the command line (--default-resources slurm_account=...).
# A cluster without accounting (sacct answers "Slurm accounting storage is disabled") needs
#   --slurm-status-command squeue
# on the command line, or the workflow polls for ever after its jobs have finished: squeue shows a finished
# job for slurm.conf's MinJobAge seconds (300 by default), which must be at least 3 x the executor's
# --slurm-init-seconds-before-status-checks (40 by default), or it asks sacct again. tests/test_slurm.py runs
# the smoke study so on a one-node cluster of its own.
executor: slurm
jobs: 100                # jobs queued at once
latency-wait: 60         # seconds to wait for a shared filesystem to show a job's outputs
retries: 1               # a preempted job is submitted once more; evolve resumes its run folders
default-resources:
  slurm_account: ""
  slurm_partition: ""
  runtime: 60
  mem_mb: 4000
  cpus_per_task: 1
# the group size: one seed a job, so 24 seeds run at once (config/config.yaml's group_size)
config:
  - group_size=1
