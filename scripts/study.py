#!/usr/bin/env python
"""python scripts/study.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("study", sys.argv[1:]))
