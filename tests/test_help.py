"""Every command's --help says what it writes, what its inputs must be, and how long it takes per unit, before the
user starts it (`tt_jax.cli.args.Parser` requires both texts)."""

from __future__ import annotations

import pytest

from tt_jax import cli


@pytest.mark.parametrize("name", cli.COMMANDS)
def test_help_names_outputs_and_duration(name, capsys):
    with pytest.raises(SystemExit) as exit:
        cli.main(name, ["--help"])
    assert exit.value.code == 0
    text = capsys.readouterr().out
    writes, takes = text.split("\nwrites: ", 1)[1].split("\ntakes: ", 1)
    assert len(writes.split()) >= 3 and len(takes.split()) >= 3, text
    assert any(unit in takes for unit in (" s ", " s,", " s)", " s;", "second", "minute")), takes
    assert "TAKES" not in text


def test_confirm_help_names_the_seeds_of_each_set_as_the_plan_does(capsys):
    from tt_jax.turn_taking.study import confirmatory

    seeds = confirmatory.load_plan()["seeds"]
    with pytest.raises(SystemExit):
        cli.main("confirm", ["--help"])
    text = " ".join(capsys.readouterr().out.split())
    sets = (f"confirmatory is seeds {seeds['confirmatory'][0]}-{seeds['confirmatory'][-1]}, exploratory seeds "
            f"{seeds['exploratory'][0]}-{seeds['exploratory'][-1]} (the plan's sets), each of "
            f"{seeds['generations']:,} generations")
    assert sets in text


def test_tt_jax_help_says_every_command_in_one_line(capsys, monkeypatch):
    monkeypatch.setattr("sys.argv", ["tt-jax", "--help"])
    with pytest.raises(SystemExit) as exit:
        cli.entry()
    assert exit.value.code == 0
    lines = capsys.readouterr().out.splitlines()
    assert set(cli.SUMMARY) == set(cli.COMMANDS)
    for name in cli.COMMANDS:
        assert any(line.split()[:1] == [name.replace("_", "-")] and cli.SUMMARY[name] in line for line in lines), name


@pytest.mark.slow  # a subprocess
def test_usage_names_the_command_as_it_was_started(tmp_path):
    import subprocess
    import sys

    started = subprocess.run([sys.executable, "-m", "tt_jax", "new-study", "--help"], capture_output=True, text=True,
                             cwd=tmp_path, timeout=300)
    assert started.returncode == 0 and started.stdout.startswith("usage: tt-jax new-study "), started.stdout[:200]
