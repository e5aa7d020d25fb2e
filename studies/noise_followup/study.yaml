# written by scripts/new_study.py; the plan (plan.json) takes the arms, seeds and generations from here,
# and its registered hash covers both files (docs/studies.md)
study: studies/noise_followup
generations: 3000
group_size: 8
export_options: "--best-every 10 --elites-every 100"   # keeps every generation the plan samples
arms:
  noise_0.05:
    config: {"game": {"sensor_noise": 0.05}}
    seeds: "56-103"
  noise_0.2:
    config: {"game": {"sensor_noise": 0.2}}
    seeds: "104-151"
