"""`tt-jax evolve`: co-evolve, resume, several seeds or several processes (see --help)."""

from __future__ import annotations

import json
import shlex
import sys
from pathlib import Path

from tt_jax import tasks
from tt_jax import durations
from tt_jax.cli import supervise
from tt_jax.cli.args import guarded, INTERRUPTED, non_negative_int, Parser, positive_int, ProgressBar, seed_list
from tt_jax.config import ConfigError
from tt_jax.run import distributed
from tt_jax.run.evolve import evolve_many
from tt_jax.run.files import read_config
from tt_jax.study.plan import registered
from tt_jax.turn_taking.config import Config


def parser() -> Parser:
    defaults = Config().ga
    p = Parser(prog="tt-jax evolve",
               writes=("OUT/ (default checkpoints/seed<N>; with --seeds one folder each): run.json, config.json, "
                       "metrics.jsonl (one line a generation) and steps/ (orbax: every generation's elites and "
                       "fitness, the resume state every --checkpoint-every generations)"),
               takes=(f"{durations.about(durations.evolve_generation())} a generation at the paper's settings, end to "
                      f"end ({durations.evolve_measured()} on {durations.machine('memory_exact')}), so "
                      f"{defaults.generations:,} generations in "
                      f"{durations.about(durations.evolve_run(defaults.generations))}; several seeds in one program "
                      f"(--seeds) cost less per seed (the games: {durations.figure(durations.seed_generation(4))} "
                      f"per seed-generation for 4 seeds, {durations.figure(durations.seed_generation(1))} for one)"),
               description="Co-evolve two populations of turn-taking agents "
               "(Iizuka & Ikegami 2004), or of another task named by --config (a JSON file such as "
               "{\"task\": \"perceptual_crossing\"}: perceptual crossing), and archive every generation's elites.")
    seed = p.add_mutually_exclusive_group()
    seed.add_argument("--seed", type=non_negative_int, default=None, help="run seed (default 0)")
    seed.add_argument("--seeds", type=seed_list, default=None,
                      help="several independent runs in one program, e.g. 0-7 or 0,3,5: each writes "
                           "OUT/seed<N> (OUT defaults to checkpoints), exactly as a single-seed run would")
    p.add_argument("--generations", type=positive_int, default=None,
                   help=f"total generations of the run (default: the config's, {defaults.generations})")
    p.add_argument("--out", type=Path, default=None,
                   help="run folder (default checkpoints/seed<SEED>); with --seeds, the folder of the runs' folders")
    p.add_argument("--resume", action="store_true", help="continue the run in --out where it stopped")
    p.add_argument("--config", type=Path, default=None, help="JSON config file (keys as in config.json of a run; "
                   "\"task\": \"perceptual_crossing\" for the PCE model, none for turn-taking)")
    p.add_argument("--checkpoint-every", type=positive_int, default=None,
                   help=f"generations per archive step (default {defaults.checkpoint_every})")
    p.add_argument("--integrator", choices=("rk4", "exact"), default=None,
                   help="vehicle integrator: the closed form of eqs. (1)-(2) (default) or the paper's RK4 "
                        "(about 13x slower)")
    p.add_argument("--plan", type=Path, default=None,
                   help="a study's registered plan (studies/NAME/plan.json, with plan.sha256 beside it): each new run "
                        "records its SHA-256 in run.json, each resumed run must carry it (docs/studies.md)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    multi = p.add_argument_group("several processes, one run (jax.distributed; docs/distributed.md)")
    multi.add_argument("--coordinator", default=None, metavar="HOST:PORT",
                       help="address of process 0's coordinator, e.g. 127.0.0.1:12355")
    multi.add_argument("--num-processes", type=positive_int, default=None, help="how many processes share the run")
    multi.add_argument("--process-id", type=non_negative_int, default=None, help="this process's index (0 writes)")
    multi.add_argument("--heartbeat-timeout", type=positive_int, default=30, metavar="SECONDS",
                       help="a process silent this long counts as lost: the others stop within about this time "
                            f"and exit with code {supervise.LOST_PROCESS} (default 30)")
    return p


def check_distributed(args) -> bool:
    """Whether the options ask for several processes; raises ConfigError for an incomplete or impossible set."""
    given = [x is not None for x in (args.coordinator, args.num_processes, args.process_id)]
    if not any(given):
        return False
    if not all(given):
        raise ConfigError("--coordinator, --num-processes and --process-id go together; give all three")
    if args.process_id >= args.num_processes:
        raise ConfigError(f"--process-id {args.process_id} must be below --num-processes {args.num_processes}")
    host, _, port = args.coordinator.rpartition(":")
    if not host or not port.isdigit():
        raise ConfigError(f"--coordinator must be HOST:PORT, got {args.coordinator!r}")
    return True


def run_folders(args) -> tuple[list[int | None], list[Path]]:
    """The seeds and run folders the options name."""
    if args.seeds is not None:
        return args.seeds, [(args.out or Path("checkpoints")) / f"seed{s}" for s in args.seeds]
    return [args.seed], [args.out if args.out is not None else Path("checkpoints") / f"seed{args.seed or 0}"]


def next_steps(run: Path, runs: int = 1) -> str:
    """What to do with a finished run, with its folder as the user named it: the report, the figures, and the
    line that opens it in Python (for several runs, those of the first)."""
    folder = shlex.quote(str(run))
    if not isinstance(read_config(run), Config):  # another task: its analyses are not these
        return "\n".join(
            [
                "next steps:",
                f"  tt-jax report {folder}   # the ring player",
                f"  tt-jax export {folder} --out EXPORT",
                f"  in Python: from tt_jax.run.archive import open_run; run = open_run({json.dumps(str(run))})",
            ]
        )
    return "\n".join([
        "next steps" + (f" (for each of the {runs} runs; the first shown):" if runs > 1 else ":"),
        f"  tt-jax figures {folder} --out {shlex.quote(str(run / 'analysis'))}   # the report shows them",
        f"  tt-jax report {folder}",
        f"  in Python: from tt_jax.run.archive import open_run; run = open_run({json.dumps(str(run))})",
    ])


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser().parse_args(argv)
    if args.coordinator is not None and not supervise.is_worker():
        return supervised(args, argv)
    if supervise.is_worker():
        supervise.die_with_parent()
    return command(args, argv)


def disk_full_advice(args, argv: list[str]) -> str:
    """What a full disk leaves and how to go on: each run folder's newest complete step (a save cut short is an
    orbax temporary folder, which the archive ignores) and the command that resumes them all."""
    _, outs = run_folders(args)
    held = []
    for out in outs:
        steps = [int(p.name) for p in (Path(out) / "steps").glob("*") if p.is_dir() and p.name.isdigit()]
        held.append(f"{out} up to generation {max(steps) - 1}" if steps else f"{out} holds no generation yet")
    again = " ".join(shlex.quote(a) for a in argv if a != "--resume")
    return (f"the archive is intact ({'; '.join(held)}); free space and resume with: tt-jax evolve "
            f"--resume {again}").rstrip()


@guarded("tt-jax evolve", interrupted="\nevolve.py: stopped at once; resume with --resume (work since the last step is "
                                   "recomputed)", full=disk_full_advice)
def command(args, argv: list[str]) -> int:
    """The runs the options name, evolved in this process (one of several with --coordinator, under
    `supervised`)."""
    progress = ProgressBar(enabled=not args.no_progress)
    if check_distributed(args):
        distributed.initialize(args.coordinator, args.num_processes, args.process_id, args.heartbeat_timeout)
    progress.enabled = progress.enabled and distributed.is_writer()
    config = tasks.load_config(args.config) if args.config is not None else None
    if args.integrator is not None and config is not None and not isinstance(config, Config):
        raise ConfigError(f"--integrator is a setting of the turn-taking vehicles; {args.config} is a "
                          f"{tasks.of(config).name} config: leave --integrator out")
    seeds, outs = run_folders(args)
    plan = None
    if args.plan is not None:
        plan = dict(plan=str(args.plan), plan_sha256=registered(args.plan, "plan", args.plan)[1])
    try:
        results = evolve_many(outs, config=config, seeds=seeds, resume=args.resume,
                              generations=args.generations, checkpoint_every=args.checkpoint_every,
                              integrator=args.integrator, on_generation=progress, plan=plan)
    finally:
        progress.close()
    where = ", ".join(str(r.path) for r in results)
    again = f"--seeds {','.join(map(str, seeds))}" + (f" --out {args.out}" if args.out else "") \
        if args.seeds is not None else f"--out {results[0].path}"
    if results[0].interrupted:
        print(f"interrupted after {results[0].generations} generations; results in {where} "
              f"(continue with: tt-jax evolve --resume {again})")
        return INTERRUPTED
    print(f"{results[0].generations} generations; results in {where}")
    print(next_steps(results[0].path, len(results)))
    return 0


@guarded("tt-jax evolve")
def supervised(args, argv: list[str]) -> int:
    """One process of a distributed run, as a child watched by this process (see `tt_jax.cli.supervise`)."""
    check_distributed(args)  # bad options: one line here, no child started
    _, outs = run_folders(args)
    again = " ".join(shlex.quote(a) for a in argv) + ("" if "--resume" in argv else " --resume")
    resume = (f"tt-jax evolve {again} on every process again (any number of them), or without "
              "--coordinator, --num-processes and --process-id on one")
    return supervise.supervise(argv, outs, args.process_id, args.num_processes, resume)
