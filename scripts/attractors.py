#!/usr/bin/env python
"""python scripts/attractors.py RUN --generation G --out DIR: see --help (tt_jax/cli/attractors.py)."""

from tt_jax.cli import script

if __name__ == "__main__":
    script("attractors")
