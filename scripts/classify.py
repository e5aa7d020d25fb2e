#!/usr/bin/env python
"""python scripts/classify.py ...: see --help (tt_jax/cli/)."""

from tt_jax.cli import script

if __name__ == "__main__":
    script("classify")
