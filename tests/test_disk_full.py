"""A full disk while writing: one line, exit code 4, the resume command; nothing written before is lost, and the
resumed archive is the one an uninterrupted run writes. ENOSPC is injected into the archive's writer (as the OS
raises it, and wrapped as orbax wraps its writer's errors)."""

import errno
import shlex

import pytest

from tt_jax.cli import main
from tt_jax.cli.args import DISK_FULL
from tt_jax.run import archive

from conftest import ROOT, SYSTEM_TESTS, system_tests, tiny_config
from test_archive import contents


def full_at(monkeypatch, step: int, wrapped: bool):
    """Writer.save raises ENOSPC when it comes to `step` (generations completed), before writing anything."""
    save = archive.Writer.save

    def failing(self, s, resume, chunk):
        if s == step:
            err = OSError(errno.ENOSPC, "No space left on device", str(self.path / "steps" / str(s)))
            if wrapped:
                raise ValueError("Failed to write checkpoint") from err
            raise err
        return save(self, s, resume, chunk)
    monkeypatch.setattr(archive.Writer, "save", failing)


@pytest.mark.parametrize("wrapped", [False, True], ids=["oserror", "wrapped"])
def test_a_full_disk_is_one_line_and_the_resume_gives_the_uninterrupted_archive(tmp_path, monkeypatch, capsys,
                                                                                  wrapped):
    config = tmp_path / "tiny.json"
    config.write_text(tiny_config().to_json())
    args = ["--config", str(config), "--seed", "3", "--generations", "10", "--no-progress"]
    assert main("evolve", args + ["--out", str(tmp_path / "whole")]) == 0
    capsys.readouterr()

    run = tmp_path / "full"
    with monkeypatch.context() as m:
        full_at(m, 8, wrapped)
        assert main("evolve", args + ["--out", str(run)]) == DISK_FULL
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert err.startswith(f"tt-jax evolve: no space left on device writing {run}/steps/8; the archive is intact ({run} "
                          "up to generation 3); free space and resume with: tt-jax evolve --resume ")
    before = contents(run)
    assert before["generations"] == [0, 1, 2, 3]  # step 4 kept, nothing lost
    # the printed command, as printed, resumes the run
    command = shlex.split(err.split("resume with: ", 1)[1])
    assert command[:3] == ["tt-jax", "evolve", "--resume"]
    assert main("evolve", command[2:]) == 0
    assert contents(run) == contents(tmp_path / "whole")


def test_a_full_disk_while_writing_a_result_is_one_line(tmp_path, monkeypatch, capsys):
    """Any command: the wrapper turns a full disk into one line and exit code 4, another OSError on a named file
    into one line and FILE_ERROR (5); one that names no file is a fault of ours and passes through."""
    from tt_jax.cli.args import FILE_ERROR, guarded

    @guarded("tt-jax confirm")
    def full(args):
        raise OSError(errno.ENOSPC, "No space left on device", "out/results.json")

    assert full(None) == DISK_FULL
    err = capsys.readouterr().err
    assert err.startswith("tt-jax confirm: no space left on device writing out/results.json; ") and err.count("\n") == 1

    @guarded("tt-jax confirm")
    def other(args):
        raise OSError(errno.EACCES, "Permission denied", "out")

    assert other(None) == FILE_ERROR
    err = capsys.readouterr().err
    assert err.startswith("tt-jax confirm: error: Permission denied (out)") and err.count("\n") == 1

    @guarded("tt-jax confirm")
    def unnamed(args):
        raise OSError(errno.EACCES, "Permission denied")

    with pytest.raises(PermissionError):
        unnamed(None)


def test_the_advice_after_a_full_disk_or_ctrl_c_may_name_the_commands_arguments(capsys):
    """`full` and `interrupted` are text, or functions of the decorated command's arguments; the command's own
    return value passes through."""
    from tt_jax.cli.args import guarded, INTERRUPTED

    @guarded("x.py", interrupted=lambda out, fail: f"x.py: interrupted; results so far in {out}",
             full=lambda out, fail: f"free space in {out}")
    def command(out, fail):
        raise fail

    assert command("DIR", OSError(errno.ENOSPC, "No space left on device", "DIR/a")) == DISK_FULL
    assert capsys.readouterr().err == "x.py: no space left on device writing DIR/a; free space in DIR\n"
    assert command("DIR", KeyboardInterrupt()) == INTERRUPTED
    assert capsys.readouterr().err == "x.py: interrupted; results so far in DIR\n"
    assert guarded("x.py", interrupted="stopped")(lambda: 3)() == 3


def small_disk(path):
    """A 256 KiB tmpfs at `path`, unmounted afterwards; skips where the tests may not mount one."""
    import os
    import subprocess

    path.mkdir()
    if not system_tests():
        pytest.skip(f"a real full disk mounts a tmpfs: set {SYSTEM_TESTS}=1 to let the tests mount one (as root)")
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(path)],
                                           capture_output=True).returncode != 0:
        pytest.skip("a real full disk needs a tmpfs, which only root may mount here")
    return path


@pytest.mark.slow
def test_a_real_full_disk_is_one_line_five_times_in_a_row(tmp_path):
    """orbax's background threads log a failed write (with tracebacks) through absl before the failure reaches
    the writer; the archive holds that log during a save, so the terminal gets the one line, every time."""
    import subprocess
    import sys
    from pathlib import Path

    disk = small_disk(tmp_path / "disk")
    config = tmp_path / "small.json"
    config.write_text(tiny_config().replace(ga={"checkpoint_every": 5}).to_json())
    script = Path(__file__).resolve().parents[1] / "scripts" / "evolve.py"
    try:
        for attempt in range(5):
            subprocess.run(["rm", "-rf", str(disk / "run")])
            r = subprocess.run([sys.executable, str(script), "--config", str(config), "--generations", "100000",
                                "--out", str(disk / "run"), "--no-progress"], capture_output=True, text=True,
                               timeout=600)
            assert r.returncode == DISK_FULL, (attempt, r.stderr[-3000:])
            assert len(r.stderr.strip().splitlines()) == 1, (attempt, r.stderr[-3000:])
            assert "no space left on device" in r.stderr and "--resume" in r.stderr
    finally:
        subprocess.run(["umount", str(disk)])


def test_an_unwritable_out_is_one_line_naming_it(tmp_path, capsys):
    """Any other OSError on a named file or folder: one line naming it, FILE_ERROR (5), nothing created."""
    from tt_jax.cli.args import FILE_ERROR

    (tmp_path / "a-file").write_text("not a folder")
    for out in ("/proc/tt-jax/run", str(tmp_path / "a-file" / "run")):
        capsys.readouterr()
        with pytest.raises(SystemExit) as exit:  # refused as the arguments are read, before any generation
            main("evolve", ["--seed", "0", "--generations", "2", "--out", out, "--no-progress"])
        code, err = exit.value.code, capsys.readouterr().err
        assert code == FILE_ERROR and len(err.strip().splitlines()) == 1 and out.rsplit("/", 1)[0] in err, err


RUN = "docs/runs/seed0"
# every command that writes, with the arguments it needs to get as far as its --out
WRITERS = {
    "evolve": ["--seed", "0", "--generations", "2"], "export": [RUN], "trails": [RUN], "noise": [RUN],
    "prediction": [RUN], "virtual": [RUN], "coupling": [RUN], "classify": [RUN], "evolution": [RUN],
    "figures": [RUN], "animate": [RUN], "attractors": [RUN, "--generation", "9900"], "report": [RUN],
    "confirm": [RUN, "--set", "exploratory"], "evidence": [RUN], "structures": [RUN], "diversity": [RUN],
    "targets": [RUN], "calibrate": ["sweeps"], "sweep_windows": ["sweeps"], "pce_replay": [], "pce_ghost": [],
}


@pytest.mark.parametrize("command", sorted(WRITERS))
def test_every_writing_command_refuses_an_unwritable_out_at_once_in_one_line(command, tmp_path, capsys,
                                                                              monkeypatch):
    """Before it computes anything (a measurement can take minutes): one line naming --out, FILE_ERROR, and
    nothing left on disk by the attempt."""
    from tt_jax.cli.args import FILE_ERROR

    monkeypatch.chdir(ROOT)
    (tmp_path / "a-file").write_text("not a folder")
    for out in ("/proc/tt-jax/out", str(tmp_path / "a-file" / "out")):
        target = out + {"animate": "/animation.gif", "report": "/report.html"}.get(command, "")
        target = out + f"/{command}.json" if command.startswith("pce_") else target
        capsys.readouterr()
        with pytest.raises(SystemExit) as exit:
            main(command, [*WRITERS[command], "--out", target])
        err = capsys.readouterr().err
        assert exit.value.code == FILE_ERROR, (command, err)
        assert len(err.strip().splitlines()) == 1 and f"--out {target}" in err and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a-file"]


def test_an_out_file_already_there_is_tried_in_its_folder_and_kept(tmp_path, capsys):
    from tt_jax.cli.args import Parser

    result = tmp_path / "ghost.json"
    result.write_text("{}")
    for out_is_file in (False, True):
        p = Parser(prog="x.py", writes="", takes="", out_is_file=out_is_file)
        p.add_argument("--out", type=str)
        assert p.parse_args(["--out", str(result)]).out == str(result)
    assert result.read_text() == "{}" and [f.name for f in tmp_path.iterdir()] == ["ghost.json"]


def test_trying_the_out_folder_leaves_nothing_behind(tmp_path):
    from tt_jax.cli.args import try_writing

    try_writing(tmp_path / "a" / "b" / "c")
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "kept").mkdir()
    (tmp_path / "kept" / "result.json").write_text("{}")
    try_writing(tmp_path / "kept")
    assert [p.name for p in (tmp_path / "kept").iterdir()] == ["result.json"]


def test_a_failed_save_puts_stderr_back_and_quiets_only_orbaxs_aftermath(monkeypatch):
    """In a notebook a full disk is one exception, and sys.stderr and absl's logger are as they were afterwards;
    from then on only the late tracebacks that run through orbax, tensorstore or asyncio are dropped, and an
    exception of the caller's own still reaches the hook it had."""
    import logging
    import sys
    import threading

    from tt_jax.run import archive

    seen = []
    monkeypatch.setattr(threading, "excepthook", lambda args: seen.append(str(args.exc_value)))
    monkeypatch.setattr(sys, "unraisablehook", sys.unraisablehook)
    monkeypatch.setattr(archive._quiet_aftermath, "done", False, raising=False)
    absl = logging.getLogger("absl")
    kept = {name: list(logging.getLogger(name).filters) for name in ("absl", "asyncio")}
    before, handlers = sys.stderr, (absl.handlers[:], absl.propagate)
    try:
        with pytest.raises(OSError):
            with archive.held_output():
                print("held, and dropped with the failure", file=sys.stderr)
                raise OSError(errno.ENOSPC, "No space left on device")
        assert sys.stderr is before and (absl.handlers, absl.propagate) == handlers
        try:
            raise RuntimeError("a fault of the caller's own")
        except RuntimeError as err:
            threading.excepthook(threading.ExceptHookArgs([type(err), err, err.__traceback__, None]))
        assert seen == ["a fault of the caller's own"]
    finally:
        for name, filters in kept.items():
            logging.getLogger(name).filters[:] = filters
