"""`tt-jax study studies/NAME --status`: where a running study stands (`tt_jax.study.progress`), from its files
alone. Kept apart from the rest of study.py so that it imports neither JAX nor scipy.stats and answers in about a
second, from another terminal, while the workflow runs (docs/studies.md, "Where it stands")."""

from __future__ import annotations

import os
import sys

from tt_jax.config import ConfigError
from tt_jax.study import progress


def wanted(argv: list[str]) -> bool:
    """Whether study.py's arguments ask for the status (then `main` answers them, not study.py)."""
    return "--status" in argv and not {"-h", "--help"} & set(argv)


def main(argv: list[str]) -> int:
    folders = [a for a in argv if not a.startswith("-")]
    others = sorted(a for a in argv if a.startswith("-") and a not in ("--status", "--no-progress"))
    try:
        if len(folders) != 1 or others:
            raise ConfigError(f"--status takes the study's folder alone (tt-jax study studies/NAME --status), got "
                              f"{' '.join(argv)}")
        print(progress.report(folders[0], cores=os.cpu_count() or 1))
    except ConfigError as err:
        print(f"tt-jax study: error: {err}", file=sys.stderr)
        return 2
    return 0
