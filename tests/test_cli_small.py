"""Small things of the command lines that a new user met: a count's message names the bound it checks, and the
end of an evolution says what to do next, with the run folder as the user named it."""

import json
import shlex

import pytest

from tt_jax.cli.args import non_negative_int, positive_int
from tt_jax.cli.evolve import main as evolve_main
from tt_jax.cli.export import main as export_main

from conftest import assert_refused, tiny_config


@pytest.mark.parametrize("value", ["-3", "0"])
def test_a_count_of_at_least_one_says_so_whatever_the_value(tmp_path, capsys, value):
    for option in ("--best-every", "--elites-every"):
        argv = [str(tmp_path / "run"), "--out", str(tmp_path / "x"), option, value]
        assert_refused(export_main, argv, f"expected a number >= 1, got {int(value)}", capsys, tmp_path)


def test_the_argument_types_check_the_bound_they_name():
    import argparse

    assert positive_int("1") == 1 and non_negative_int("0") == 0
    for parse, least, bad in ((positive_int, 1, ("0", "-3", "x", "1.5")), (non_negative_int, 0, ("-1", "x"))):
        for text in bad:
            with pytest.raises(argparse.ArgumentTypeError, match=f">= {least}, got"):
                parse(text)


def test_the_end_of_a_run_prints_the_next_steps_with_the_folder_as_given(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tiny.json").write_text(tiny_config().to_json())
    run = "my runs/seed0"  # relative, with a space: quoted for the shell, a string literal for Python
    assert evolve_main(["--config", "tiny.json", "--out", run, "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert f"results in {run}" in out
    assert f"tt-jax report {shlex.quote(run)}\n" in out
    assert f"tt-jax figures {shlex.quote(run)} --out {shlex.quote(run + '/analysis')}" in out
    assert f"open_run({json.dumps(run)})" in out
    assert str(tmp_path) not in out  # the folder as the user gave it, not resolved


def test_a_config_that_is_not_utf8_is_one_line_and_exit_2(tmp_path, capsys):
    """A UTF-16 file (an editor's, starting with the bytes ff fe) is bad input like any other: one line naming
    it, exit 2, and nothing written (it was a 24-line UnicodeDecodeError)."""
    config = tmp_path / "utf16.json"
    config.write_bytes(json.dumps(tiny_config().to_dict()).encode("utf-16"))
    assert config.read_bytes()[:2] == b"\xff\xfe"
    assert_refused(evolve_main, ["--config", str(config), "--out", str(tmp_path / "run")], "not UTF-8", capsys,
                   tmp_path)
    assert not (tmp_path / "run").exists()
