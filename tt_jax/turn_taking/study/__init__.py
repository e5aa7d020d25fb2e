"""Turn-taking's studies: the plug a study of this model runs on (plug.py, found by `tt_jax.tasks.study_plug`),
the per-seed measures and claims it decides (rows.py), its power table, plan template and page; the confirmatory
study's measure and decision (confirmatory_measure.py, confirmatory.py) and the exploratory evidence pipeline
(evidence.py, claims.py) whose claims they measure, with the matched windows of regular and chaotic pairs."""
