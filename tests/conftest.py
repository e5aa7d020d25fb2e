import hashlib
import shutil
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


def damage_step(run: Path, step: int, how: str = "garbage") -> None:
    """Damage the array files of one archive step: overwrite them ("garbage"), cut them in half ("truncate"),
    or remove the step ("delete")."""
    folder = Path(run) / "steps" / str(step)
    if how == "delete":
        shutil.rmtree(folder)
        return
    for f in folder.rglob("*"):
        if f.is_file() and f.parent.name == "d":
            data = f.read_bytes()
            f.write_bytes(b"garbage" if how == "garbage" else data[: len(data) // 2])


def assert_refused(main, argv, words: str, capsys, *watched: Path) -> None:
    """main(argv) is bad input: exit code 2, one line on stderr naming `words`, no file under `watched` changed."""
    before = [snapshot(w) for w in watched]
    try:
        code = main(argv)
    except SystemExit as exit:
        code = exit.code
    err = capsys.readouterr().err
    assert code == 2, argv
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, (argv, err)
    assert words in err, (argv, err)
    assert [snapshot(w) for w in watched] == before, argv
