#!/usr/bin/env python
"""Co-evolve turn-taking agents: python scripts/evolve.py --seed 0 (see --help)."""

import sys

from tt_jax.evolve import main

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
