#!/usr/bin/env python
"""python scripts/classify.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("classify", sys.argv[1:]))
