"""The perceptual crossing experiment (PCE), written from the research code that published it:
oist/ecsu-cnru-pce-simulation at tag 1.0.0 (commit 6840b13, the commit of its pub_data/), with its GA library
oist/ecsu-pyevolver 0.7.0 (the CTRNN). Two agents on a ring, each driven by a small CTRNN, touch their
partner, the partner's shadow and a fixed object; the DISTANCE performance rewards staying close.

The same shape as every model (docs/extending.md):

    config.py   every number (the toolkit's defaults)
    model/      trials (start positions) -> dynamics (genotype, CTRNN, sensor, motors, one trial) ->
                performance (per trial, MIN / MEAN)
    batch/      evaluate (pairs x trials in float64), trace (a pair's trials step by step, for showing them)
    task.py     perceptual crossing as a task of the engine, registered in tt_jax.tasks
    analysis/   pubdata (the toolkit's published runs replayed), ghost (a recorded partner in place of a live one)
"""
