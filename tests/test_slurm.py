"""The workflow on a real SLURM cluster: a single node started here (munge, slurmctld and slurmd, with a
slurm.conf of the test's own and no accounting database), the smoke study run through tt_jax/workflow/profiles/slurm,
one evolve job cancelled with scancel while it runs. The workflow resubmits it, the run resumes, and every file
the study writes is the local run's, byte for byte.

It changes the machine (a slurm.conf under /etc, daemons, perhaps an apt install), so it runs only when asked:
TT_JAX_SYSTEM_TESTS=1, as .ci/run sets it. Then, where SLURM is missing and the tests run as root, Debian's
slurm-wlm and munge are installed with apt-get; elsewhere the test skips, with the reason. The conf it writes
carries a marker line, so that one a killed run left behind is recognised and removed, never taken for a
cluster of someone else's."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import time
import warnings
from pathlib import Path

import pytest

from conftest import ROOT, run_smoke, smoke_files, smoke_study, SYSTEM_TESTS, system_tests

PROFILE = ROOT / "tt_jax" / "workflow" / "profiles" / "slurm"
GENERATIONS = 60  # config/smoke_study/study.yaml
SYSTEM_CONF = Path("/etc/slurm/slurm.conf")
MARKER = "# written by tt-jax's tests/test_slurm.py; removed when the test ends"
TOOLS = ("slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo", "munged", "munge")
# a cluster without accounting: the executor must ask squeue, and squeue shows a finished job for MinJobAge
# seconds, which must outlast the executor's longest pause between checks (its interval grows by 10 s a check)
STATUS = ["--slurm-status-command", "squeue", "--slurm-init-seconds-before-status-checks", "2"]


def which(tool: str) -> str | None:
    return shutil.which(tool) or shutil.which(tool, path="/usr/sbin:/usr/bin")


def install() -> str | None:
    """None when SLURM and munge are there (installing them where possible), else why not."""
    if all(which(t) for t in TOOLS):
        return None
    if not (shutil.which("apt-get") and os.geteuid() == 0):
        return "no SLURM here (needs root and apt-get to install Debian's slurm-wlm and munge)"
    warnings.warn("the SLURM test is installing Debian's slurm-wlm and munge system-wide with apt-get (the tests "
                  "run as root and slurmctld is missing)", stacklevel=1)
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    command = ["apt-get", "install", "-y", "-q", "slurm-wlm", "munge"]
    if subprocess.run(command, capture_output=True, env=env).returncode != 0:  # no package lists yet
        subprocess.run(["apt-get", "update", "-q"], capture_output=True, env=env)
        subprocess.run(command, capture_output=True, env=env)
    missing = [t for t in TOOLS if not which(t)]
    return f"apt-get could not install SLURM ({', '.join(missing)} missing)" if missing else None


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("", 0))
        return s.getsockname()[1]


def slurm_conf(folder: Path) -> Path:
    host = subprocess.run(["hostname", "-s"], capture_output=True, text=True).stdout.strip()
    memory = int(next(l for l in Path("/proc/meminfo").read_text().splitlines() if l.startswith("MemTotal"))
                 .split()[1]) // 1024 * 9 // 10
    for sub in ("state", "spool", "log"):
        (folder / sub).mkdir()
    conf = folder / "slurm.conf"
    conf.write_text("\n".join([
        MARKER, "ClusterName=ttjax", f"SlurmctldHost={host}", "SlurmUser=root",
        f"SlurmctldPort={free_port()}", f"SlurmdPort={free_port()}",
        f"StateSaveLocation={folder / 'state'}", f"SlurmdSpoolDir={folder / 'spool'}",
        f"SlurmctldPidFile={folder / 'slurmctld.pid'}", f"SlurmdPidFile={folder / 'slurmd.pid'}",
        f"SlurmctldLogFile={folder / 'log' / 'slurmctld.log'}", f"SlurmdLogFile={folder / 'log' / 'slurmd.log'}",
        "AuthType=auth/munge", "ProctrackType=proctrack/linuxproc", "TaskPlugin=task/none",
        "JobAcctGatherType=jobacct_gather/none", "AccountingStorageType=accounting_storage/none",
        "SchedulerType=sched/backfill", "SelectType=select/cons_tres", "SelectTypeParameters=CR_CPU",
        "MpiDefault=none", "ReturnToService=2", "MinJobAge=300", "KillWait=2", "InactiveLimit=0",
        f"NodeName={host} CPUs={os.cpu_count()} RealMemory={memory} State=UNKNOWN",
        "PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP", ""]))
    return conf


def left_behind() -> None:
    """A conf and daemons a killed run of this test left: recognised by the marker, stopped and removed."""
    if SYSTEM_CONF.exists() and SYSTEM_CONF.read_text().startswith(MARKER):
        for daemon in ("slurmctld", "slurmd"):
            subprocess.run(["pkill", "-f", f"{which(daemon) or daemon} -D"], capture_output=True)
        SYSTEM_CONF.unlink()


def munge_works() -> bool:
    encoded = subprocess.run(["munge", "-n"], capture_output=True)
    return encoded.returncode == 0 and subprocess.run(["unmunge"], input=encoded.stdout,
                                                      capture_output=True).returncode == 0


@pytest.fixture(scope="module")
def slurm(tmp_path_factory):
    """A one-node cluster for this module: the environment its commands need (SLURM_CONF)."""
    if not system_tests():
        pytest.skip(f"the SLURM test writes {SYSTEM_CONF} and starts daemons: set {SYSTEM_TESTS}=1 to run it")
    why = install()
    if why:
        pytest.skip(why)
    left_behind()
    started_munge = False
    if not munge_works():
        Path("/run/munge").mkdir(parents=True, exist_ok=True)
        shutil.chown("/run/munge", "munge", "munge")
        subprocess.run([which("munged"), "--force"], capture_output=True)  # as root: --force
        started_munge = True
        if not munge_works():
            pytest.skip("munge does not start here (munged --force)")
    # the jobstep executor drops every SLURM_* variable (SLURM_CONF too) before the srun inside a job, so srun
    # reads the configuration from its default place: the test's own goes there, where no cluster has one
    if SYSTEM_CONF.exists():
        pytest.skip(f"{SYSTEM_CONF} exists: this machine has a SLURM cluster of its own, which the test leaves alone")
    folder = tmp_path_factory.mktemp("slurm")
    conf = slurm_conf(folder)
    env = {**os.environ, "SLURM_CONF": str(conf)}
    daemons = []
    try:
        SYSTEM_CONF.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(conf, SYSTEM_CONF)
        for daemon in ("slurmctld", "slurmd"):  # in the foreground (-D), so that the test stops them
            daemons.append(subprocess.Popen([which(daemon), "-D"] + (["-c"] if daemon == "slurmctld" else []),
                                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT))
            time.sleep(1)
        for _ in range(120):
            state = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, env=env).stdout
            if state.strip() == "idle":
                break
            time.sleep(0.5)
        else:
            pytest.fail(f"the SLURM node never became idle; {folder / 'log'} has the daemons' logs")
        yield env
    finally:
        subprocess.run(["scancel", "--full", "--user", "root"], capture_output=True, env=env)
        for daemon in daemons:
            daemon.terminate()
            try:
                daemon.wait(30)
            except subprocess.TimeoutExpired:
                daemon.kill()
        SYSTEM_CONF.unlink(missing_ok=True)
        if started_munge:
            pid = Path("/run/munge/munged.pid")
            if pid.exists():
                subprocess.run(["kill", pid.read_text().strip()], capture_output=True)


def running_evolve_jobs(env) -> list[str]:
    out = subprocess.run(["squeue", "-h", "-t", "RUNNING", "-o", "%i|%k"], capture_output=True, text=True,
                         env=env).stdout
    return [line.split("|")[0] for line in out.splitlines() if "evolve" in line]


def saved_steps(run: Path) -> list[int]:
    steps = run / "steps"
    return sorted(int(p.name) for p in steps.iterdir() if p.name.isdigit()) if steps.is_dir() else []


@pytest.mark.slow
def test_the_smoke_study_on_slurm_is_the_local_run_and_a_cancelled_job_resumes(slurm, smoke_local, tmp_path):
    local_root, cache, code, out = smoke_local
    assert code == 0, out
    study = smoke_study(tmp_path)
    env = {**slurm, **cache}  # the jobs share the local run's compiled programs, as a cluster's shared disk would
    start = time.perf_counter()
    workflow = run_smoke(tmp_path, "--profile", str(PROFILE), "--default-resources", "slurm_account=none",
                         "slurm_partition=debug", *STATUS, env=env, popen=True)
    cancelled = None
    try:
        while workflow.poll() is None and cancelled is None:  # an evolve job that has saved a step and goes on
            for job in running_evolve_jobs(env):
                runs = [r for r in study.glob("runs/*/seed*") if 0 < (saved_steps(r) or [0])[-1] < GENERATIONS]
                if runs:
                    subprocess.run(["scancel", job], env=env, check=True)
                    cancelled = (job, [(r, saved_steps(r)[-1]) for r in runs])
                    break
            time.sleep(0.2)
        output, _ = workflow.communicate(timeout=1800)
    finally:
        if workflow.poll() is None:
            workflow.kill()
    seconds = time.perf_counter() - start
    assert workflow.returncode == 0, output
    assert cancelled is not None, "no evolve job was caught running: " + output
    job, caught = cancelled
    # the retry found the run folder and resumed it: without --resume, evolve.py refuses a folder holding a run
    assert f"SLURM-job '{job}' failed" in output and "CANCELLED" in output, output
    local = smoke_files(local_root / "studies" / "smoke")
    here = smoke_files(study)
    assert sorted(here) == sorted(local) and len(local) > 20
    differ = [name for name in local if here[name] != local[name]]
    assert not differ, differ
    print(f"the smoke study on SLURM: {seconds:.0f} s, job {job} cancelled at steps {caught}")
