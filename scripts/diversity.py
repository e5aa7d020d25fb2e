#!/usr/bin/env python
"""python scripts/diversity.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("diversity", sys.argv[1:]))
