#!/usr/bin/env python
"""python scripts/sweep_windows.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("sweep_windows", sys.argv[1:]))
