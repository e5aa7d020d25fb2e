"""A run: the host loop that evaluates, breeds (tt_jax.ga), archives and handles signals (evolve), the run
folder and its orbax steps (archive), and several processes sharing one run (distributed)."""
