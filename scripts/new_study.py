#!/usr/bin/env python
"""python scripts/new_study.py ...: see --help (tt_jax/cli/)."""

from tt_jax.cli import script

if __name__ == "__main__":
    script("new_study")
