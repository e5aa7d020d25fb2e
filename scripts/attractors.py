#!/usr/bin/env python
"""python scripts/attractors.py RUN --generation G --out DIR: see --help (tt_jax/cli/attractors.py)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("attractors", sys.argv[1:]))
