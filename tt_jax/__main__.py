"""`python -m tt_jax COMMAND [ARGS ...]`: as the tt-jax console script (tt_jax.cli.entry)."""

from tt_jax.cli import entry

entry()
