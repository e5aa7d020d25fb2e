#!/usr/bin/env python
"""python scripts/register.py ...: see --help (tt_jax/cli/)."""

import sys

from tt_jax.cli import main

if __name__ == "__main__":
    sys.exit(main("register", sys.argv[1:]))
