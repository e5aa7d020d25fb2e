import hashlib
from pathlib import Path

import pytest

from tt_jax.config import Config


def tiny_config(**ga) -> Config:
    """A config small enough that a whole evolution takes about a second after compilation."""
    return Config().replace(
        ga={"population": 4, "elites": 2, "generations": 6, "checkpoint_every": 4, **ga},
        game={"episode_lengths": [20, 30]},
        vehicle={"substeps": 10},
    )


@pytest.fixture
def tiny():
    return tiny_config()


def snapshot(folder: Path) -> dict[str, str]:
    """Every file below `folder` and a hash of its bytes: to check that nothing on disk changed."""
    folder = Path(folder)
    if not folder.exists():
        return {}
    return {
        str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }
