"""python scripts/figures.py RUN [options]: see --help."""

import sys

from tt_jax.analysis.cli import figures_main

if __name__ == "__main__":
    sys.exit(figures_main())
