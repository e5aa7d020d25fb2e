"""Perceptual crossing's studies: the plug a study of this model runs on (plug.py, found by
`tt_jax.tasks.study_plug`), its claims and measures (claims.py), and the light timing a study's registration and
status read (timing.py)."""
