"""The turn-taking model of Iizuka & Ikegami (2004), in the shape every model of tt-jax has (docs/extending.md):

    config.py   every number of the model (the paper's where it gives one; docs/model.md keeps the table)
    model/      one game of two agents: each equation of the paper in one place
    batch/      a generation's games in one compiled call (evaluate), replays for the analyses (replay)
    task.py     the model as a task of the engine (tt_jax.protocol), registered in tt_jax.tasks
    analysis/   the re-analyses of archived runs: paper section 4 and the confirmatory study's measures

Imports point down that list and to the shared layers below it (docs/extending.md, tests/test_layers.py).
"""
