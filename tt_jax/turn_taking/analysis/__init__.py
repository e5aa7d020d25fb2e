"""Batch re-analyses of an archived run (paper section 4 and beyond). Each module owns one analysis: a pure
function that replays games in vmapped batches and returns its numbers, and a `plot` that draws its figure.
`tt_jax.cli.analysis` gives every analysis the same command line (`tt-jax <analysis> RUN ...`)."""
