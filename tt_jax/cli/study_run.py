"""`tt-jax study run studies/NAME [-c N] [--profile P] [-n] [-- SNAKEMAKE OPTIONS]`: the whole study, every look
its rule reaches, by the workflow shipped in the package (tt_jax/workflow). The same jobs as the repository's
`snakemake --configfile studies/NAME/study.yaml`, from a checkout or from the wheel alone; resumable (a second
call goes on where the first stopped, and does nothing once the study is decided)."""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
from pathlib import Path

import tt_jax.workflow
from tt_jax.config import ConfigError
from tt_jax.study import design

PROG = "tt-jax study run"


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit code 2, as for every other bad input
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def parser() -> argparse.ArgumentParser:
    p = _Parser(
        prog=PROG, description="Run a registered study to its end: evolve each look's seeds, export, measure, decide "
                               "each look, and decide the study (docs/studies.md). Runs Snakemake on the workflow "
                               "shipped with tt-jax; see where it stands with `tt-jax study status studies/NAME`.",
        epilog="writes: the study's runs, exports and results (study.yaml's runs, exports, results), and logs/NAME/ "
               "(each job's log); Snakemake's own state in .snakemake/\ntakes: `tt-jax register` predicts it",
        usage=f"{PROG} studies/NAME [-c N] [--profile P] [-n] [-- SNAKEMAKE OPTIONS]",
        formatter_class=argparse.RawDescriptionHelpFormatter)  # the epilog's two lines kept
    p.add_argument("study", type=Path, help="the study's folder (studies/NAME), as its study.yaml names it")
    p.add_argument("-c", "--cores", type=int, default=None,
                   help="cores the jobs may use at once (default: all of this machine's; with --profile, the "
                        "profile's)")
    p.add_argument("--profile", default=None,
                   help=f"a Snakemake profile: one shipped with tt-jax by name ({', '.join(tt_jax.workflow.profiles())}"
                        f") or a profile folder; e.g. slurm, with --default-resources slurm_account=A after --")
    p.add_argument("-n", "--dry-run", action="store_true", help="list the jobs it would run, and run none")
    return p


def split(argv: list[str]) -> tuple[list[str], list[str]]:
    """(this command's arguments, Snakemake's: whatever follows `--`, passed on as it is)."""
    if "--" not in argv:
        return argv, []
    at = argv.index("--")
    return argv[:at], argv[at + 1:]


def error(message: str) -> int:
    print(f"{PROG}: error: {message}", file=sys.stderr)
    return 2


def command(argv: list[str]) -> list[str]:
    """The Snakemake command line that runs the study of `argv` (checked: ConfigError where it cannot run)."""
    own, extra = split(argv)
    args = parser().parse_args(own)
    design.load(args.study, configs=False)  # the folder and its study.yaml, in one line where they are wrong
    if importlib.util.find_spec("snakemake") is None:
        raise ConfigError("the study's workflow needs Snakemake, which is not installed: pip install "
                          "'tt-jax[workflow]'")
    line = [sys.executable, "-m", "snakemake", "--snakefile", str(tt_jax.workflow.folder() / "Snakefile"),
            "--configfile", str(args.study / design.STUDY_FILE), "--printshellcmds"]
    if args.profile is not None:
        shipped = tt_jax.workflow.folder() / "profiles" / args.profile
        line += ["--profile", str(shipped if shipped.is_dir() else args.profile)]
    told = {"-c", "--cores", "-j", "--jobs", "--profile"} & {a.split("=")[0] for a in extra}
    if args.cores is not None or (args.profile is None and not told):  # Snakemake's own -c after --, as it is
        line += ["--cores", str(args.cores) if args.cores is not None else "all"]
    if args.dry_run:
        line.append("--dry-run")
    return line + extra


def main(argv: list[str]) -> int:
    try:
        line = command(argv)
    except ConfigError as err:
        return error(str(err))
    try:
        return subprocess.run(line).returncode
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted; every finished job's files are kept: run the same command again to go on",
              file=sys.stderr)
        return 130
