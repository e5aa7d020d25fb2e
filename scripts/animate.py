"""python scripts/animate.py RUN [options]: see --help."""

import sys

from tt_jax.analysis.cli import animate_main

if __name__ == "__main__":
    sys.exit(animate_main())
