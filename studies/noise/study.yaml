# The noise study (studies/noise/preregistration.md): does evolving under stronger sensor noise change which kind of
# turn-taking evolves? Three arms of the default config that differ only in the evolution's sensor noise.
# Run it: snakemake --configfile studies/noise/study.yaml -c 2   (docs/studies.md)
study: studies/noise            # this folder, as seen from the folder snakemake runs in
generations: 3000
group_size: 8                   # seeds evolved in one program: one arm a job
runs: checkpoints/studies/noise # run folders (not committed); the exports are
exports: studies/noise/exports
results: studies/noise/results
export_options: ""              # scripts/export.py's defaults: best pair of every 10th generation, elites of every 100th
arms:
  noise_0.05:
    config: {game: {sensor_noise: 0.05}}
    seeds: "32-39"
  noise_0.1:
    config: {game: {sensor_noise: 0.1}}
    seeds: "40-47"
  noise_0.2:
    config: {game: {sensor_noise: 0.2}}
    seeds: "48-55"
