"""The perceptual crossing experiment (PCE), written from the research code that published it:
oist/ecsu-cnru-pce-simulation at tag 1.0.0 (commit 6840b13, the commit of its pub_data/), with its GA library
oist/ecsu-pyevolver 0.7.0 (the CTRNN). Two agents on a ring, each driven by a small CTRNN, touch their
partner, the partner's shadow and a fixed object; the DISTANCE performance rewards staying close.

config (every number) -> trials (start positions) -> model (genotype, CTRNN, sensor, motors, one trial) ->
performance (per trial, MIN / MEAN) -> evaluate (pairs x trials in float64) -> pubdata (the published runs).
"""
