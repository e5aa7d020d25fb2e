"""python scripts/targets.py RUN [RUN ...] --out DIR: see --help."""

import sys

from tt_jax.analysis.cli import targets_main

if __name__ == "__main__":
    sys.exit(targets_main())
