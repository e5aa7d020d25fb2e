import hashlib
import os
import shutil
import subprocess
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


CHROMIUM = Path("/usr/bin/chromium")


@pytest.fixture(scope="session")
def browser():
    """Headless Debian chromium driven by playwright, installed with apt-get where missing and possible: one for
    the whole session, shared by every page test (playwright's sync API runs one at a time in a process)."""
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is in the test extras")
    if not CHROMIUM.exists() and shutil.which("apt-get") and os.geteuid() == 0:
        install = ["apt-get", "install", "-y", "-q", "chromium"]
        if subprocess.run(install, capture_output=True).returncode != 0:  # no package lists yet on a fresh machine
            subprocess.run(["apt-get", "update", "-q"], capture_output=True)
            subprocess.run(install, capture_output=True)
    if not CHROMIUM.exists():
        pytest.skip(f"no {CHROMIUM}, and it could not be installed (needs root and apt-get: apt-get install chromium)")
    with sync_api.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=str(CHROMIUM))
        yield chromium
        chromium.close()
