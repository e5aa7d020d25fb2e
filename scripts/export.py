#!/usr/bin/env python
"""python scripts/export.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("export", sys.argv[1:]))
