#!/usr/bin/env python
"""python scripts/pce_replay.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("pce_replay", sys.argv[1:]))
