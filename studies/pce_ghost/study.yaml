# written by tt-jax new-study; the plan (plan.json) takes the arms, seeds and generations from here,
# and its registered hash covers both files (docs/studies.md)
study: studies/pce_ghost
generations: 1000
group_size: 4
export_options: ""   # keeps every generation the plan samples
arms:
  cs2:
    config: "config/models/pce_cs2.json"
    seeds: "208-231"
