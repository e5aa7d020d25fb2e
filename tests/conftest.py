import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import warnings
from contextlib import contextmanager
from pathlib import Path

import jax
import pytest

from tt_jax.turn_taking.config import Config

_compile_cache: str | None = None


def pytest_configure(config):
    """JAX set up as the commands set it (tt_jax.reproducible(): one CPU device a core, the instruction set), so
    that what a test computes in-process is what the commands compute; and the test session shares its compiled
    programs through a compilation cache of its own.

    Every `evolve` builds a new `Evaluator`, whose `jax.jit` is a new function, and many analyses jit a new
    lambda per call: without this, each of the suite's tiny evolutions and analysis commands compiles the same
    program again (seconds of compilation for a fraction of a second of work). JAX's persistent cache, keyed by
    the compiled program itself, hands back the executable XLA already built. The folder is this session's and
    is removed at its end, so every `pytest` starts cold, from nothing built before; JAX still traces every
    call, so the tracing counts of test_traces.py and test_evaluate.py are unchanged, and subprocesses (the slow
    tests' scripts) compile as a user's run does.

    With JAX_COMPILATION_CACHE_DIR set (`JAX_COMPILATION_CACHE_DIR=~/.cache/tt-jax-xla pytest -m "not slow"`),
    that folder is used instead and kept: a later run of the fast loop then compiles only the programs that
    changed (JAX keys each entry by the program, the JAX and XLA versions and flags and the device; keep such a
    folder on the machine that filled it)."""
    import tt_jax

    tt_jax.reproducible()
    global _compile_cache
    if jax.config.jax_compilation_cache_dir is None:
        _compile_cache = tempfile.mkdtemp(prefix="tt_jax_tests_xla_")
        jax.config.update("jax_compilation_cache_dir", _compile_cache)
    # every program, however small (the defaults keep only those that took a second to compile)
    if "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS" not in os.environ:
        jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    if "JAX_PERSISTENT_CACHE_MIN_ENTRY_SIZE_BYTES" not in os.environ:
        jax.config.update("jax_persistent_cache_min_entry_size_bytes", -1)


def pytest_unconfigure(config):
    if _compile_cache is not None:
        shutil.rmtree(_compile_cache, ignore_errors=True)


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


# on the tests that damage a step: orbax leaves an asyncio callback behind when the damaged step fails to
# restore, reported when the event loop closes as an unraisable exception; no fault of tt-jax's
ORBAX_LEFTOVER = pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")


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
    capsys.readouterr()  # what earlier calls printed (a successful run's progress bars) is not this call's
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


ROOT = Path(__file__).resolve().parent.parent
SMOKE_STUDY = ROOT / "config" / "smoke_study"
# what the smoke study writes: each file must be the same bytes however the study ran (locally, on SLURM)
SMOKE_OUTPUTS = ("results/results.json", "results/table.md", "results/per_seed.md", "results/seed*.json",
                 "results/looks/look*.json", "results/index.html", "results/attractors/seed*.json",
                 "exports/*/seed*/*.json", "runs/*/seed*/metrics.jsonl")


def smoke_study(root: Path) -> Path:
    """config/smoke_study copied to ROOT/studies/smoke and registered there (--underpowered: 3 seeds an arm cannot
    decide anything, and the registration says so)."""
    shutil.copytree(SMOKE_STUDY, root / "studies" / "smoke")
    registered = subprocess.run([sys.executable, str(ROOT / "scripts" / "register.py"), "studies/smoke",
                                 "--underpowered"], cwd=root, capture_output=True, text=True)
    assert registered.returncode == 0, registered.stdout + registered.stderr
    return root / "studies" / "smoke"


def run_smoke(root: Path, *extra, env: dict | None = None, timeout: int = 1800, popen: bool = False):
    """The study's workflow on ROOT/studies/smoke, as a user runs it (`tt-jax study run`, Snakemake's options
    `extra` after --): (exit code, output), or the process with `popen`."""
    command = [sys.executable, "-m", "tt_jax", "study", "run", "studies/smoke", "--", "--directory", str(root), *extra]
    kwargs = dict(cwd=root, text=True, env={**os.environ, **(env or {})})
    if popen:
        return subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, **kwargs)
    r = subprocess.run(command, capture_output=True, timeout=timeout, **kwargs)
    return r.returncode, r.stdout + r.stderr


def smoke_files(study: Path) -> dict[str, bytes]:
    return {str(f.relative_to(study)): f.read_bytes() for pattern in SMOKE_OUTPUTS for f in sorted(study.glob(pattern))}


@pytest.fixture(scope="session")
def smoke_local(tmp_path_factory):
    """The smoke study registered and run locally (`-c 2`) once for the session: (root, env, code, output). The
    jobs share their compiled programs through a cache of the run's own."""
    root = tmp_path_factory.mktemp("smoke_local")
    smoke_study(root)
    env = dict(JAX_COMPILATION_CACHE_DIR=str(root / "xla"))
    code, out = run_smoke(root, "-c", "2", env=env)
    return root, env, code, out


CHROMIUM = Path("/usr/bin/chromium")
# tests that change the machine (apt installs, files under /etc, daemons, mounts) run only when asked:
# TT_JAX_SYSTEM_TESTS=1 (as .ci/run sets it); otherwise they use what is there, or skip and say so
SYSTEM_TESTS = "TT_JAX_SYSTEM_TESTS"


def system_tests() -> bool:
    return os.environ.get(SYSTEM_TESTS) == "1"


@pytest.fixture(scope="session")
def browser():
    """Headless Debian chromium driven by playwright, installed with apt-get where missing and possible: one for
    the whole session, shared by every page test (playwright's sync API runs one at a time in a process)."""
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is in the test extras")
    if not CHROMIUM.exists() and not system_tests():
        pytest.skip(f"no {CHROMIUM}: install Debian's chromium, or set {SYSTEM_TESTS}=1 to let the tests install it "
                    f"(as root, with apt-get)")
    if not CHROMIUM.exists() and shutil.which("apt-get") and os.geteuid() == 0:
        # said where the run's output shows it (the warnings summary), not only in README.md
        warnings.warn("the report's browser tests are installing Debian's chromium system-wide with apt-get "
                      "(the tests run as root and /usr/bin/chromium is missing)", stacklevel=1)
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


@contextmanager
def opened_report(browser, run_folder: Path):
    """A run's report.html opened from disk in the session's browser, once everything is drawn: (tab, errors),
    errors being the script and console errors the page raised (a test's last line checks them)."""
    tab = browser.new_page(viewport={"width": 1300, "height": 1000})
    errors = []
    tab.on("pageerror", lambda err: errors.append(str(err)))
    tab.on("console", lambda msg: msg.type == "error" and errors.append(msg.text))
    try:
        tab.goto((Path(run_folder) / "report.html").resolve().as_uri())
        tab.wait_for_selector("body[data-ready]", timeout=30_000)
        yield tab, errors
    finally:
        tab.close()


def stat(tab, name: str) -> float:
    """A number the player shows, at full precision (its data-value)."""
    return float(tab.get_attribute(f"#stat-{name}", "data-value"))
