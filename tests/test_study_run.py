"""`tt-jax study run`: the Snakemake command line it builds (the packaged workflow and profiles, the cores, what
follows `--`), its refusals in one line; and the schedule that predicts a study's wall time from its jobs."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest

import tt_jax.workflow
from conftest import ROOT, SMOKE_STUDY
from tt_jax.cli import study_run
from tt_jax.config import ConfigError
from tt_jax.study import schedule

TIMES = schedule.Times(evolve_start=10.0, seed_generation=0.5, export=3.0, measure=6.0, look=4.0, decide=8.0,
                       threads=dict(evolve=2, export=1, measure=2, decide=1))


@pytest.fixture
def smoke(tmp_path, monkeypatch):
    shutil.copytree(SMOKE_STUDY, tmp_path / "studies" / "smoke")
    monkeypatch.chdir(tmp_path)
    return "studies/smoke"


def test_the_command_runs_the_packaged_workflow_on_the_study(smoke):
    line = study_run.command([smoke])
    snakefile = line[line.index("--snakefile") + 1]
    assert line[:3] == [sys.executable, "-m", "snakemake"] and snakefile == str(tt_jax.workflow.folder() / "Snakefile")
    assert line[line.index("--configfile") + 1] == "studies/smoke/study.yaml"
    assert line[line.index("--cores") + 1] == "all" and "--dry-run" not in line
    line = study_run.command([smoke, "-c", "3", "-n", "--", "--config", "run_uncommitted=true"])
    assert line[line.index("--cores") + 1] == "3" and "--dry-run" in line
    assert line[-2:] == ["--config", "run_uncommitted=true"]


def test_a_profile_is_the_packaged_one_by_name_and_sets_the_cores(smoke, tmp_path):
    assert "slurm" in tt_jax.workflow.profiles()
    line = study_run.command([smoke, "--profile", "slurm"])
    assert line[line.index("--profile") + 1] == str(tt_jax.workflow.folder() / "profiles" / "slurm")
    assert "--cores" not in line  # the profile's jobs, not this machine's cores
    assert study_run.command([smoke, "--profile", str(tmp_path)])[-2:] == ["--profile", str(tmp_path)]
    assert "--cores" not in study_run.command([smoke, "--", "-c", "2"])  # Snakemake's own, as given


def test_a_folder_that_is_no_study_is_one_line_and_exit_2(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError, match="no study.yaml in nowhere"):
        study_run.command(["nowhere"])
    assert study_run.main(["nowhere"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("tt-jax study run: error: ") and err.count("\n") == 1, err
    done = subprocess.run([sys.executable, "-m", "tt_jax", "study", "run", "--cores", "x"], capture_output=True,
                          text=True, cwd=tmp_path)
    assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr


def test_the_packaged_workflow_ships_with_the_package():
    names = {p.name for p in tt_jax.workflow.folder().iterdir()}
    assert {"Snakefile", "jobs.smk", "study.smk", "defaults.yaml", "profiles"} <= names
    assert tt_jax.workflow.threads() == dict(evolve=2, export=1, measure=2, decide=1)
    assert (ROOT / "pyproject.toml").read_text().count('"tt_jax.workflow" = ["Snakefile", "*.smk"') == 1


@pytest.mark.slow
def test_the_dry_run_lists_the_first_looks_jobs(smoke):
    done = subprocess.run([sys.executable, "-m", "tt_jax", "register", smoke, "--underpowered"], capture_output=True,
                          text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    done = subprocess.run([sys.executable, "-m", "tt_jax", "study", "run", smoke, "-n"], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    out = done.stdout + done.stderr
    assert "-m tt_jax evolve --seeds 0,1 --out studies/smoke/runs/quiet --generations 60" in out, out
    assert "scripts/" not in out


# --- the schedule ------------------------------------------------------------------------------------------

def test_jobs_that_need_every_core_run_one_after_another_and_one_core_jobs_side_by_side():
    two = [schedule.Job("evolve", 10.0, 2), schedule.Job("evolve", 10.0, 2)]
    assert schedule.wall(two, 2) == 20.0 and schedule.wall(two, 4) == 10.0
    one = [schedule.Job("export", 3.0, 1)] * 4
    assert schedule.wall(one, 2) == 6.0 and schedule.wall(one, 1) == 12.0
    assert schedule.wall([schedule.Job("evolve", 10.0, 8)], 2) == 10.0  # more threads than cores: all of them


def test_a_job_waits_for_what_it_needs_and_never_overlaps_a_job_placed_later_in_time():
    jobs = [schedule.Job("a", 10.0, 1), schedule.Job("b", 5.0, 1, (0,)), schedule.Job("c", 12.0, 2)]
    # b starts at 10 (after a); c needs both cores: after a and b, at 15, not at 10 beside b
    assert schedule.wall(jobs, 2) == 27.0


def test_the_smoke_studys_jobs_are_the_workflows():
    arms = [[0, 1, 2], [3, 4, 5]]
    first = schedule.jobs(arms, [2, 3], upto=1, generations=60, group_size=3, times=TIMES)
    every = schedule.jobs(arms, [2, 3], upto=2, generations=60, group_size=3, times=TIMES)
    count = lambda jobs, name: sum(j.name == name for j in jobs)
    assert [count(first, n) for n in ("evolve", "export", "measure", "look", "decide")] == [2, 4, 4, 1, 1]
    assert [count(every, n) for n in ("evolve", "export", "measure", "look", "decide")] == [4, 6, 6, 2, 1]
    assert schedule.groups([0, 1, 2, 3, 4], [2, 5], 2) == [[0, 1], [2, 3], [4]]
    # on 2 cores every evolve and measure job is alone; the exports of a group run two at a time
    evolve = 2 * (10.0 + 60 * 2 * 0.5)
    assert schedule.wall(first, 2) == evolve + 2 * 3.0 + 4 * 6.0 + 4.0 + 8.0
    # a look's seeds are evolved only after the look before it is decided
    look = next(i for i, j in enumerate(every) if j.name == "look")
    assert all(look in j.after for j in every[look + 1:] if j.name == "evolve")


def test_the_time_left_counts_what_each_seed_still_needs():
    row = lambda seed, generations, exported=False, measured=False: dict(seed=seed, generations=generations,
                                                                        exported=exported, measured=measured)
    left = lambda arms, last=False: schedule.left(arms, generations=60, group_size=3, times=TIMES, cores=2, last=last)
    # nothing run: one evolve job an arm (start-up and every generation), then exports, measures, the look
    fresh = [[row(0, 0), row(1, 0)], [row(3, 0), row(4, 0)]]
    assert left(fresh) == 2 * (10.0 + 120 * 0.5) + 2 * 3.0 + 4 * 6.0 + 4.0
    assert left(fresh, last=True) == left(fresh) + 8.0
    # half-way: the remaining generations only; evolved to the end: no evolve job; measured: the look alone
    assert left([[row(0, 30), row(1, 30)]]) == 10.0 + 60 * 0.5 + 3.0 + 2 * 6.0 + 4.0
    assert left([[row(0, 60), row(1, 60)]]) == 3.0 + 2 * 6.0 + 4.0
    assert left([[row(0, 60, True, True), row(1, 60, True, True)]]) == 4.0
