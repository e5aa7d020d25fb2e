#!/usr/bin/env python
"""python scripts/pce_ghost.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("pce_ghost", sys.argv[1:]))
