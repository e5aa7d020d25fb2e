"""Every command line of tt-jax, behind one argument layer (`args`). `scripts/NAME.py` are shims that call
`main("NAME")`; the same entry points are importable, e.g. `tt_jax.cli.main("trails", ["RUN"])`."""

from __future__ import annotations

import sys

ANALYSES = ("trails", "noise", "prediction", "virtual", "coupling", "classify", "evolution")
COMMANDS = ("evolve", "calibrate", "export", "evidence", "confirm", "register", "new_study", "study", "attractors", "animate", "figures", "diversity", "structures", "targets", "report", "pce_replay", "pce_ghost", "sweep_windows") + ANALYSES


def entry() -> None:
    """`tt-jax COMMAND [ARGS ...]`, the console script a wheel installs (and `python -m tt_jax COMMAND`): the
    command scripts/COMMAND.py runs in a checkout, from any folder."""
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(f"usage: tt-jax COMMAND [ARGS ...] (tt-jax COMMAND --help for each)\ncommands: {', '.join(COMMANDS)}",
              file=sys.stdout if args else sys.stderr)
        sys.exit(0 if args else 2)
    name = args[0].replace("-", "_")
    if name not in COMMANDS:
        print(f"tt-jax: error: no command {args[0]!r}; the commands are {', '.join(COMMANDS)}", file=sys.stderr)
        sys.exit(2)
    sys.argv = [f"tt-jax {args[0]}", *args[1:]]
    script(name)


def script(name: str) -> None:
    """A script's whole life: `main(name)` on the process's arguments, then exit with its code. After a full disk
    (exit code 4: one line said what is intact and how to resume) the process ends at once, without the
    interpreter's teardown, where orbax's and tensorstore's pending callbacks would print tracebacks about an
    event loop already closed under that line; every file is closed, and whole or untouched, by then."""
    import os

    from tt_jax.cli.args import DISK_FULL

    code = main(name)
    if code == DISK_FULL:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


def main(name: str, argv: list[str] | None = None) -> int:
    """Run command `name` (a script's name without .py) on `argv` (default: the process's arguments). JAX is
    set up first as every committed result was computed (`tt_jax.reproducible()`: a no-op after the first call)."""
    import tt_jax

    tt_jax.reproducible()
    argv = sys.argv[1:] if argv is None else argv
    if name == "evolve":
        from tt_jax.cli.evolve import main as command
    elif name == "calibrate":
        from tt_jax.cli.calibrate import main as command
    elif name == "export":
        from tt_jax.cli.export import main as command
    elif name == "evidence":
        from tt_jax.cli.evidence import main as command
    elif name == "confirm":
        from tt_jax.cli.confirm import main as command
    elif name == "register":
        from tt_jax.cli.register import main as command
    elif name == "study":
        from tt_jax.cli.study import main as command
    elif name == "new_study":
        from tt_jax.cli.new_study import main as command
    elif name == "attractors":
        from tt_jax.cli.attractors import main as command
    elif name == "report":
        from tt_jax.cli.report import main as command
    elif name == "sweep_windows":
        from tt_jax.cli.calibrate import windows_main as command
    elif name == "pce_replay":
        from tt_jax.cli.pce_replay import main as command
    elif name == "pce_ghost":
        from tt_jax.cli.pce_ghost import main as command
    elif name in ANALYSES:
        from tt_jax.cli import analysis

        return analysis.main(name, argv)
    elif name in COMMANDS:
        from tt_jax.cli import analysis

        command = getattr(analysis, f"{name}_main")
    else:
        raise ValueError(f"no command {name!r}; known: {', '.join(COMMANDS)}")
    return command(argv)
