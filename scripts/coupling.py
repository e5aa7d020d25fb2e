"""python scripts/coupling.py RUN [options]: see --help."""

import sys

from tt_jax.analysis.cli import main

if __name__ == "__main__":
    sys.exit(main("coupling"))
