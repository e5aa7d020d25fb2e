"""python scripts/diversity.py RUN [RUN ...] --out DIR: see --help."""

import sys

from tt_jax.analysis.cli import diversity_main

if __name__ == "__main__":
    sys.exit(diversity_main())
