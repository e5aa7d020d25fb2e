"""Every command line of tt-jax, behind one argument layer (`args`). `scripts/NAME.py` are shims that call
`main("NAME")`; the same entry points are importable, e.g. `tt_jax.cli.main("trails", ["RUN"])`."""

from __future__ import annotations

import importlib
import sys

ANALYSES = ("trails", "noise", "prediction", "virtual", "coupling", "classify", "evolution")
# every command: the function that runs it on its arguments, as "module:function" (imported when it runs, so
# that one command's --help does not import every other's dependencies); an analysis's function takes its name
TABLE = {
    "evolve": "tt_jax.cli.evolve:main", "calibrate": "tt_jax.cli.calibrate:main", "export": "tt_jax.cli.export:main",
    "evidence": "tt_jax.cli.evidence:main", "confirm": "tt_jax.cli.confirm:main",
    "register": "tt_jax.cli.register:main", "new_study": "tt_jax.cli.new_study:main", "study": "tt_jax.cli.study:main",
    "attractors": "tt_jax.cli.attractors:main", "animate": "tt_jax.cli.analysis:animate_main",
    "figures": "tt_jax.cli.analysis:figures_main", "diversity": "tt_jax.cli.analysis:diversity_main",
    "structures": "tt_jax.cli.analysis:structures_main", "targets": "tt_jax.cli.analysis:targets_main",
    "report": "tt_jax.cli.report:main", "pce_replay": "tt_jax.cli.pce_replay:main",
    "pce_ghost": "tt_jax.cli.pce_ghost:main", "sweep_windows": "tt_jax.cli.calibrate:windows_main",
    **{name: "tt_jax.cli.analysis:main" for name in ANALYSES},
}
COMMANDS = tuple(TABLE)
# what each command does, in one line for `tt-jax --help` (each command's own --help says the rest)
SUMMARY = {
    "evolve": "co-evolve two populations for a seed (or several, or several processes); resume after a crash",
    "calibrate": "a calibration sweep: configs of a sweep file evolved over seeds",
    "export": "a run's compact export, small enough to commit, that every analysis reads",
    "evidence": "the section-4 claims measured on every sampled generation's best pair of runs",
    "confirm": "the confirmatory study: measure runs and decide the preregistered claims",
    "register": "register a study's plan before any seed runs: can it decide, how long, its hash",
    "new_study": "write a study folder (study.yaml, plan.json, preregistration.md) from one command",
    "study": "a registered study: `study run` runs it to its end, `study status` says where it stands, `study` "
             "alone measures and decides",
    "attractors": "the three-attractor figure of one pair",
    "animate": "animate the best pair of one generation: both agents and their rear scopes",
    "figures": "every analysis of a run with its default options, numbers and figures",
    "diversity": "compare the behavioural diversity of runs (e.g. of population structures) on one scale",
    "structures": "compare population structures with the run as the unit",
    "targets": "measure the turn-taking targets of runs at one generation; export their best pairs",
    "report": "a run's report: one HTML file that works offline",
    "pce_replay": "replay the perceptual-crossing toolkit's published runs",
    "pce_ghost": "the perceptual-crossing ghost study",
    "sweep_windows": "every run of a calibration sweep scored by windows",
    "trails": "the best pair's trails with and without sensor noise (paper 4.1)",
    "noise": "turn performance against noise strength; noise-induced turn-taking (paper 4.1)",
    "prediction": "prediction error around role switches (paper 4.2)",
    "virtual": "live against recorded (virtual) partner under perturbation (paper 4.3)",
    "coupling": "best agents coupled across generations (paper 4.4)",
    "classify": "label archived generations regular / chaotic / no turn-taking (Lyapunov exponent)",
    "evolution": "best fitness per generation and the best pair's trails in a grid (paper figures)",
}


def entry() -> None:
    """`tt-jax COMMAND [ARGS ...]`, the console script a wheel installs (and `python -m tt_jax COMMAND`): the
    command scripts/COMMAND.py runs in a checkout, from any folder."""
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        width = max(map(len, COMMANDS))
        lines = "\n".join(f"  {name.replace('_', '-'):<{width}}  {SUMMARY[name]}" for name in COMMANDS)
        print(f"usage: tt-jax COMMAND [ARGS ...] (tt-jax COMMAND --help for each)\ncommands:\n{lines}",
              file=sys.stdout if args else sys.stderr)
        sys.exit(0 if args else 2)
    name = args[0].replace("-", "_")
    if name not in COMMANDS:
        print(f"tt-jax: error: no command {args[0]!r}; the commands are {', '.join(COMMANDS)}", file=sys.stderr)
        sys.exit(2)
    sys.argv = [f"tt-jax {args[0]}", *args[1:]]
    script(name)


def script(name: str) -> None:
    """A script's whole life: `main(name)` on the process's arguments, then exit with its code, through the
    interpreter's teardown (atexit handlers, jax.distributed's shutdown). After a failed save the archive
    quiets what orbax's and tensorstore's pending callbacks print of it at teardown (run.archive's
    _quiet_aftermath), so a full disk stays one line."""
    sys.exit(main(name))


def main(name: str, argv: list[str] | None = None) -> int:
    """Run command `name` (a script's name without .py) on `argv` (default: the process's arguments). JAX is
    set up first as every committed result was computed (`tt_jax.reproducible()`: a no-op after the first call)."""
    argv = sys.argv[1:] if argv is None else argv
    if name == "study" and argv[:1] == ["run"]:  # the workflow, in processes of its own: nothing to set up here
        from tt_jax.cli import study_run

        return study_run.main(argv[1:])
    if name == "study":
        from tt_jax.cli import study_status

        if argv[:1] == ["status"]:
            return study_status.main([*argv[1:], "--status"])
        if study_status.wanted(argv):  # read from files alone: no JAX to set up
            return study_status.main(argv)
    import tt_jax

    tt_jax.reproducible()
    if name not in TABLE:
        raise ValueError(f"no command {name!r}; known: {', '.join(COMMANDS)}")
    module, _, function = TABLE[name].partition(":")
    command = getattr(importlib.import_module(module), function)
    if name in ANALYSES:
        return command(name, argv)
    return command(argv)
