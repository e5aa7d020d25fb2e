# The smoke study: a study folder's whole path (register, evolve, export, measure, decide, forest plot) in
# minutes, on 2 arms x 2 seeds x 60 generations, saved every 10 so that a job stopped midway resumes (the SLURM
# test cancels one). A test of the machinery, not a result: tests/test_studies.py
# copies this folder to DIR/studies/smoke, registers it there and runs
#   snakemake --configfile studies/smoke/study.yaml --directory DIR -c 2
study: studies/smoke
generations: 60
group_size: 3
runs: studies/smoke/runs
export_options: "--best-every 5 --elites-every 10"   # the plan's dense and base steps
arms:
  quiet:
    config: {game: {sensor_noise: 0.05}, ga: {checkpoint_every: 10}}
    seeds: "0-1"
  loud:
    config: {game: {sensor_noise: 0.2}, ga: {checkpoint_every: 10}}
    seeds: "3-4"
