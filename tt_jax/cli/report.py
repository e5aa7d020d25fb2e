"""tt-jax report RUN: the run's report, one HTML file that works offline (tt_jax/report): the overview's
curves and analyses, and a player of the best pairs' games (of a perceptual crossing run: its trials on the
ring)."""

from __future__ import annotations

from pathlib import Path

from tt_jax import tasks
from tt_jax import durations
from tt_jax.cli.args import guarded, non_negative_int, Parser, positive_int
from tt_jax.config import ConfigError
from tt_jax.pce.batch import trace
from tt_jax.run.archive import open_run
from tt_jax.run import select

# At most 100 generations' games (spread:K gives K evenly spaced ones): about 2.5 MB whatever the run's length.
GENERATIONS = "spread:100"
STEPS, NOISE_SEED = 1000, 0  # a turn-taking run's defaults; a perceptual crossing trial is as long as its config says


def parser() -> Parser:
    p = Parser(prog="tt-jax report", out_is_file=True,
               writes='RUN/report.html (or --out): one self-contained HTML file',
               takes=durations.takes("report", "for a 10,000-generation export with the default --generations "
                                     "spread:100"),
               description="Write a run's report: one self-contained HTML file (no server, "
               "nothing fetched) with the fitness and (turn) performance curves, every analysis in RUN/analysis, "
               "and a player of the best pair's game of each chosen generation (of a perceptual crossing run: "
               "some of its trials, on the ring).")
    p.add_argument("run", type=Path, help="run folder written by tt-jax evolve")
    p.add_argument("--out", type=Path, default=None, help="the HTML file (default RUN/report.html)")
    p.add_argument("--generations", default=GENERATIONS,
                   help=f"generations in the player: last, all, step:S (the multiples of S), spread:K (K evenly "
                        f"spaced), A-B:S or a list (default {GENERATIONS})")
    p.add_argument("--steps", type=positive_int, default=None,
                   help=f"steps of each game (default {STEPS}; turn-taking runs only)")
    p.add_argument("--noise-seed", type=non_negative_int, default=None,
                   help=f"seed of the noisy games' sensor noise (default {NOISE_SEED}; turn-taking runs only)")
    p.add_argument("--trials", default=None,
                   help="perceptual crossing runs: the best pairs' trials in the player, 'all' or a list like 0,1,5 "
                        "(default the first 4)")
    p.add_argument("--analysis", type=Path, default=None, help="folder of analysis JSON (default RUN/analysis)")
    return p


def refuse_a_folder(out: Path) -> None:
    """Refuse an --out that is a folder before any game is played (one whose folder cannot be written is refused
    earlier, by the parser's try: FILE_ERROR)."""
    if out.is_dir():
        raise ConfigError(f"--out {out} is a folder; give the path of the HTML file")


def write(out: Path, text: str) -> None:
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text, encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"--out {out}: cannot write it ({err.strerror or err})") from None


def task_options(args, run) -> dict:
    """The options of the run's task (build's steps, noise_seed, trials); another task's option is refused."""
    if tasks.of(run.config) is tasks.PERCEPTUAL_CROSSING:
        given = [f"--{name}" for name, v in (("steps", args.steps), ("noise-seed", args.noise_seed)) if v is not None]
        if given:
            raise ConfigError(f"{given[0]} is a setting of the turn-taking games; {args.run} is a perceptual crossing "
                              f"run, whose trials last its config's {run.config.pce.trials.num_steps} steps without "
                              f"noise: leave {given[0]} out")
        return dict(steps=run.config.pce.trials.num_steps, noise_seed=None,
                    trials=trace.trial_indices(args.trials, run.config.pce))
    if args.trials is not None:
        raise ConfigError(f"--trials is a setting of perceptual crossing runs; {args.run} is a turn-taking run: "
                          "leave --trials out")
    return dict(steps=STEPS if args.steps is None else args.steps,
                noise_seed=NOISE_SEED if args.noise_seed is None else args.noise_seed, trials=None)


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax report")
def command(args) -> int:
    from tt_jax.report import page

    run = open_run(args.run)
    gens = select.parse_generations(args.generations, run)
    options = task_options(args, run)
    out = args.out if args.out is not None else run.path / "report.html"
    refuse_a_folder(out)
    analysis = args.analysis if args.analysis is not None else run.path / "analysis"
    text, info = page.build(run, gens, options["steps"], options["noise_seed"], analysis,
                            f"tt-jax run report: {args.run}", options["trials"])
    write(out, text)
    for note in info["notes"]:
        print(f"tt-jax report: {note}")
    games = (f"games of {info['steps']} steps" if info["trials"] is None else
             f"best pairs, {len(info['trials'])} trials of {info['steps']} steps each")
    print(f"wrote {out}: {out.stat().st_size / 1e6:.2f} MB, {len(gens)} generations' {games} "
          f"(generations {gens[0]}..{gens[-1]}), {info['panels']} analysis panels, in {info['seconds']:.1f} s")
    return 0
