# The smoke study: a study folder's whole path (write, register, evolve, export, measure, decide at two looks,
# forest plot, page) in minutes, on 2 arms x 3 seeds x 60 generations, saved every 10 so that a job stopped
# midway resumes (the SLURM test cancels one). A test of the machinery, not a result. Written by
#   tt-jax new-study studies/smoke --generations 60 --group-size 3 --runs studies/smoke/runs \
#     --arm quiet 0-2 '{"game": {"sensor_noise": 0.05}, "ga": {"checkpoint_every": 10}}' \
#     --arm loud 3-5 '{"game": {"sensor_noise": 0.2}, "ga": {"checkpoint_every": 10}}' \
#     --compare regular_fraction loud above quiet 0.1 --compare turn_taking_fraction loud above quiet 0.1 \
#     --paper turn_taking_evolves quiet --looks 2,3 --title "..."
# tests/test_studies.py copies this folder to DIR/studies/smoke, registers it there (--underpowered: 3 seeds an arm
# cannot decide anything) and runs   snakemake --configfile studies/smoke/study.yaml --directory DIR -c 2
study: studies/smoke
generations: 60
group_size: 3
export_options: "--best-every 5 --elites-every 10"   # keeps every generation the plan samples
runs: studies/smoke/runs
run_uncommitted: true   # its copies under test are no git repositories; a real study's registration is committed
arms:
  quiet:
    config: {"game": {"sensor_noise": 0.05}, "ga": {"checkpoint_every": 10}}
    seeds: "0-2"
  loud:
    config: {"game": {"sensor_noise": 0.2}, "ga": {"checkpoint_every": 10}}
    seeds: "3-5"
