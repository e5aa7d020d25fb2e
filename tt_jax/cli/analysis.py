"""The command lines of the analyses (`tt-jax <name> RUN ...`). Each writes NAME.json (its numbers and the
options that produced them) and NAME.png to --out (default RUN/analysis) and prints one summary line; bad input
gets one line and exit code 2, as everywhere in tt-jax. Analysis options are command-line values, saved in the
JSON beside the numbers; the model's own numbers always come from the run's config.json."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from tt_jax import durations
from tt_jax.cli.args import (add_progress, floats, guarded, ints, non_negative_float, non_negative_int, options_record,
                             Parser, positive_int, progress)
from tt_jax.config import ConfigError
from tt_jax.run.archive import ArchiveError, open_run, write_atomic
from tt_jax.run import select
from tt_jax.study import common
from tt_jax.turn_taking.analysis import reports, targets as targets_


def _parser(name: str, description: str, generations_default: str) -> argparse.ArgumentParser:
    p = Parser(prog=f"tt-jax {name}", description=description, writes=f"OUT/{name}.json (its numbers and options) and "
               f"OUT/{name}.png (OUT: RUN/analysis unless --out)", takes=durations.takes(name, TAKES[name]))
    p.add_argument("run", type=Path, help="run folder written by tt-jax evolve")
    p.add_argument("--out", type=Path, default=None, help="folder for the results (default RUN/analysis)")
    p.add_argument("--generations", default=generations_default,
                   help=f"archived generations: last, all, step:S (the multiples of S), spread:K (K evenly spaced), "
                        f"A-B:S or a list (default {generations_default})")
    p.add_argument("--steps", type=positive_int, default=1000, help="steps per game (default 1000)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="seed of the analysis's own randomness")
    add_progress(p)
    return p


# --- the analyses: each takes (run, options) and returns (numbers, figure, summary line) ---------------------

def picked(args, *names) -> dict:
    """The command's options that an analysis takes, by name."""
    return {name: getattr(args, name) for name in names}


def trails(run, args):
    return reports.trails(run, **picked(args, "generations", "noise", "steps", "seed"))


def noise(run, args):
    return reports.noise(run, **picked(args, "generations", "levels", "repeats", "steps", "seed", "tp_threshold",
                                             "min_switches"))


def prediction(run, args):
    return reports.prediction(run, **picked(args, "generations", "steps", "window", "permutations", "seed"))


VIRTUAL_TARGETS = ("trail", "blip", "noise", "heading", "open_loop", "senses")  # = analysis.virtual.TARGETS


def _virtual_targets(text: str) -> str:
    """--target: one of VIRTUAL_TARGETS, a comma list of them, or 'all'; kept as written (canonical)."""
    names = list(VIRTUAL_TARGETS) if text.strip() == "all" else [t.strip() for t in text.split(",")]
    bad = [t for t in names if t not in VIRTUAL_TARGETS]
    if bad or len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"expected 'all' or a comma list of {', '.join(VIRTUAL_TARGETS)} "
                                         f"without repeats, got {text!r}")
    return "all" if text.strip() == "all" else ",".join(names)


def virtual(run, args):
    if args.strengths is None:  # recorded in the options as the analysis read them
        args.strengths = reports.default_strengths(args.target)
    return reports.virtual(run, **picked(args, "generations", "times", "steps", "target", "strengths", "repeats",
                                               "seed", "threshold", "settle"))


def coupling(run, args):
    return reports.coupling(run, **picked(args, "generations", "generations_b", "focus_a", "focus_b", "steps",
                                                "noise", "repeats", "seed"),
                          progress=lambda it, total, desc: progress(it, total, desc, not args.no_progress))


def classify(run, args):
    return reports.classify(run, **picked(args, "finite_time", "steps", "generations", "transient", "min_switches",
                                                "lambda_threshold", "seed"))


def evolution(run, args):
    return reports.evolution(run, **picked(args, "generations", "steps"))


def _add_noise_options(p):
    p.add_argument("--levels", type=floats, default=floats("0:0.3:16"),
                   help="noise amplitudes, a list or A:B:N (default 0:0.3:16; 0 is always included)")
    p.add_argument("--repeats", type=positive_int, default=16, help="noise seeds per level (default 16)")
    p.add_argument("--tp-threshold", type=non_negative_float, default=0.1,
                   help="mean turn performance that counts as turn-taking (default 0.1)")
    p.add_argument("--min-switches", type=non_negative_float, default=targets_.MIN_SWITCHES,
                   help="mean role switches that count as turn-taking (default 6, as the targets)")


# measured with each analysis's defaults on a committed export (docs/runs/seed0), on the project's 2-core machine;
# most of a short call is start-up and compiling
# what each analysis's measured time (tt_jax/data/benchmarks/durations.json, on docs/runs/seed0) is the time of
TAKES = {
    "trails": "for the default one generation",
    "noise": "for the default one generation (16 levels x 16 repeats)",
    "prediction": "for the default one generation",
    "virtual": "for the default one generation, one target, 3 strengths x 16 repeats",
    "coupling": "for the default spread:50 x spread:50 matrix of 2,500 games",
    "classify": "for the default 50 generations",
    "evolution": "(it reads metrics.jsonl and plays no game; timed as tt-jax figures --only evolution)",
}


ANALYSES = {
    "trails": (
        trails,
        "Best pair's trails with and without sensor noise (paper 4.1).",
        "last",
        lambda p: p.add_argument(
            "--noise",
            type=non_negative_float,
            default=None,
            help="noise amplitude of the noisy trail (default: the run's sensor_noise)",
        ),
    ),
    "noise": (
        noise,
        "Turn performance against noise strength; noise-induced turn-taking (paper 4.1).",
        "last",
        _add_noise_options,
    ),
    "prediction": (
        prediction,
        "Prediction error around role switches (paper 4.2).",
        "last",
        lambda p: (
            p.add_argument(
                "--window", type=positive_int, default=10, help="steps either side of a switch (default 10)"
            ),
            p.add_argument(
                "--permutations",
                type=positive_int,
                default=1000,
                help="random placements of the switches for the p-value (default 1000)",
            ),
        ),
    ),
    "virtual": (
        virtual,
        "Live against recorded (virtual) partner under perturbation (paper 4.3).",
        "last",
        lambda p: (
            p.add_argument("--times", type=ints, default=[340], help="kick steps (default 340)"),
            p.add_argument(
                "--target",
                type=_virtual_targets,
                default="trail",
                help="trail: displace B (live) / its recorded trail (virtual), the "
                "paper's; senses: kick A's inputs; or blip, noise, heading, "
                "open_loop (tt_jax.turn_taking.analysis.virtual), a comma list or all: "
                "every target of the list at once (default trail)",
            ),
            p.add_argument(
                "--strengths",
                type=floats,
                default=None,
                help="displacements of B in distance units (default 0.1,1,5), or kick "
                "sizes on A's inputs with --target senses (default 0.01,0.03,0.1); "
                "with other or several targets distance units for all (senses: "
                "kicks of strength / distance_scale; default 0.1,1,10)",
            ),
            p.add_argument(
                "--repeats",
                type=positive_int,
                default=16,
                help="random kick directions per time, the same for every strength and target (default 16)",
            ),
            p.add_argument(
                "--threshold",
                type=non_negative_float,
                default=20.0,
                help="departure of A's trail (distance units) that counts as divergence (default 20)",
            ),
            p.add_argument(
                "--settle",
                type=non_negative_int,
                default=100,
                help="steps after the kick before role switches count towards recovery (default 100)",
            ),
        ),
    ),
    "coupling": (
        coupling,
        "Best agents coupled across generations (paper 4.4).",
        "spread:50",
        lambda p: (
            p.add_argument("--generations-b", default=None, help="B's generations (default: as --generations)"),
            p.add_argument(
                "--focus-a",
                type=non_negative_int,
                default=None,
                help="A generation whose row is plotted (default the last)",
            ),
            p.add_argument(
                "--focus-b",
                type=non_negative_int,
                default=None,
                help="B generation whose column is plotted (default the last)",
            ),
            p.add_argument("--noise", type=non_negative_float, default=0.0, help="sensor noise (default 0)"),
            p.add_argument("--repeats", type=positive_int, default=1, help="noise seeds per pairing (default 1)"),
        ),
    ),
    "classify": (
        classify,
        "Label archived generations regular / chaotic / no turn-taking (Lyapunov exponent "
        "of the coupled system, switch-interval CV, area covered); beside it the conditional exponents "
        "lambda_A|B and lambda_B|A (each agent against the other's recorded trail).",
        "spread:50",
        lambda p: (
            p.add_argument(
                "--transient",
                type=non_negative_int,
                default=200,
                help="steps before the exponent is measured (default 200)",
            ),
            p.add_argument(
                "--min-switches",
                type=non_negative_float,
                default=targets_.MIN_SWITCHES,
                help="fewer role switches than this, or one agent above 70 %% of "
                "the turn time: no turn-taking (default 6)",
            ),
            p.add_argument(
                "--lambda-threshold",
                type=non_negative_float,
                default=0.01,
                help="exponent per step above which a pair is chaotic (default 0.01)",
            ),
            p.add_argument(
                "--finite-time",
                default=None,
                metavar="A-B",
                help="steps [A, B) of the game over which the finite-time exponents "
                "are averaged, inside --steps (default 340-1000, left out when "
                "the game is shorter)",
            ),
        ),
    ),
    "evolution": (
        evolution,
        "Best fitness per generation and the best pair's trails in a grid (paper figs).",
        "spread:8",
        lambda p: None,
    ),
}


def parser(name: str) -> argparse.ArgumentParser:
    analyse, description, default, add = ANALYSES[name]
    p = _parser(name, description, default)
    add(p)
    return p


def run_analysis(name: str, run, args, out: Path) -> tuple[list[Path], str]:
    analyse = ANALYSES[name][0]
    numbers, figures, line = analyse(run, args)
    numbers = dict(run=str(run.path), seed=run.seed, options=options_record(args), **numbers)
    if isinstance(figures, tuple):  # several figures: NAME.json, NAME_1.png, ...
        paths = common.write_results(out, name, numbers)
        paths += [common.write_figure(out, f"{name}_{i}", fig) for i, fig in enumerate(figures, 1)]
        return paths, line
    return common.write_results(out, name, numbers, figures), line


def main(name: str, argv=None) -> int:
    args = parser(name).parse_args(argv)
    return guarded(f"tt-jax {name}")(analysis_command)(name, args)  # one function for every analysis: prog by its name


def analysis_command(name: str, args) -> int:
    run = open_run(args.run)
    out = args.out if args.out is not None else run.path / "analysis"
    paths, line = run_analysis(name, run, args, out)
    print(line)
    print("wrote " + ", ".join(map(str, paths)))
    return 0


def animate_parser() -> Parser:
    p = Parser(prog="tt-jax animate", out_is_file=True,
               writes='--out: the animation (.gif, or .mp4 with ffmpeg)',
               takes=durations.takes("animate", "for the last generation's default game"),
               description="Animate the best pair of one generation: both agents, their rear "
               "scopes and trails (GIF with Pillow; MP4 needs ffmpeg).")
    p.add_argument("run", type=Path, help="run folder written by tt-jax evolve")
    p.add_argument("--generation", default="last", help="archived generation (default last)")
    p.add_argument("--steps", type=positive_int, default=500, help="steps of the game (default 500)")
    p.add_argument("--every", type=positive_int, default=5, help="steps per frame (default 5)")
    p.add_argument("--noise", type=non_negative_float, default=0.0, help="sensor noise amplitude (default 0)")
    p.add_argument("--out", type=Path, default=None, help="output .gif or .mp4 (default RUN/analysis/animation_G.gif)")
    return p


def animate_main(argv=None) -> int:
    return animate_command(animate_parser().parse_args(argv))


@guarded("tt-jax animate")
def animate_command(args) -> int:
    from tt_jax.turn_taking.analysis import animate, trails

    if args.out is not None and args.out.suffix not in (".gif", ".mp4"):
        raise ConfigError(f"--out {args.out}: the animation must be a .gif or .mp4 file")
    run = open_run(args.run)
    gens = select.parse_generations(args.generation, run)
    if len(gens) != 1:
        raise ArchiveError("--generation: give one generation")
    g = gens[0]
    a, b = select.best_pairs(run, [g])
    result = trails.trails(a, b, run.config, args.steps, args.noise)["noisy" if args.noise else "noise_free"]
    one = {k: v[0] for k, v in result.items()}
    out = args.out if args.out is not None else run.path / "analysis" / f"animation_{g}.gif"
    out.parent.mkdir(parents=True, exist_ok=True)
    frames = animate.animate(one, run.config, out, every=args.every)
    print(f"wrote {out} ({frames} frames of generation {g})")
    return 0


FIGURES = ("evolution", "trails", "noise", "prediction", "virtual", "coupling", "classify")


def figures_parser() -> Parser:
    p = Parser(prog="tt-jax figures",
               writes='OUT/NAME.json and OUT/NAME.png of every analysis listed above, and the fitness figure',
               takes=durations.takes("figures", "for a 10,000-generation export at every analysis's defaults"),
               description="Every analysis of a run with its default options, numbers and "
               "figures into one folder (" + ", ".join(FIGURES) + ").")
    p.add_argument("run", type=Path, help="run folder written by tt-jax evolve")
    p.add_argument("--out", type=Path, required=True, help="folder for every NAME.json and NAME.png")
    p.add_argument("--only", default=None, help="comma-separated subset of: " + ", ".join(FIGURES))
    return p


def figures_main(argv=None) -> int:
    return figures_command(figures_parser().parse_args(argv))


@guarded("tt-jax figures")
def figures_command(args) -> int:
    names = args.only.split(",") if args.only else list(FIGURES)
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ConfigError(f"--only: unknown analysis {unknown[0]!r}; choose from {', '.join(FIGURES)}")
    run = open_run(args.run)
    for name in names:
        options = parser(name).parse_args([str(args.run), "--out", str(args.out)])
        paths, line = run_analysis(name, run, options, args.out)
        print(f"{name}: {line}", flush=True)
    print(f"figures in {args.out}")
    return 0


def _runs_parser(prog: str, description: str, writes: str, takes: str) -> Parser:
    """The parser of a command over several runs: run folders, and the --out folder it writes `writes` to."""
    p = Parser(prog=prog, description=description, writes=f"OUT/: {writes}", takes=takes)
    p.add_argument("runs", type=Path, nargs="+", help="run folders written by tt-jax evolve")
    p.add_argument("--out", type=Path, required=True, help=f"folder for {writes}")
    return p


def diversity_parser() -> Parser:
    p = _runs_parser("tt-jax diversity", "Compare the behavioural diversity of runs, e.g. of the three population "
                     "structures (ga.structure), on one common scale.", "diversity.json and diversity.png",
                     durations.takes("diversity", "for two runs at the default --generations spread:20"))
    p.add_argument("--generations", default="spread:20",
                   help="generations of each run whose best pairs are described; the last must hold the elites, "
                        "whose genotypic diversity is reported (default spread:20)")
    p.add_argument("--steps", type=positive_int, default=1000, help="steps per game (default 1000)")
    return p


def diversity_main(argv=None) -> int:
    return diversity_command(diversity_parser().parse_args(argv))


@guarded("tt-jax diversity")
def diversity_command(args) -> int:
    from tt_jax.turn_taking.analysis import diversity

    runs = [open_run(path) for path in args.runs]
    result = diversity.compare(runs, args.generations, args.steps)
    result["options"] = options_record(args)
    paths = common.write_results(args.out, "diversity", result, diversity.plot(result))
    print("; ".join(f"{k}: {v['mean']:.2f} over {v['runs']} runs" for k, v in result["by_structure"].items()))
    print("wrote " + ", ".join(map(str, paths)))
    return 0


def structures_parser() -> Parser:
    p = _runs_parser("tt-jax structures", "Compare population structures (ga.structure) with the run as the unit: "
                     "genotypic diversity within and between populations, behavioural diversity and switch rates, "
                     "and turn-taking with the own lineage's relatives against other lineages.",
                     "structures.json, structures.png and structures.md",
                     durations.takes("structures", "for the 24 runs of 10,000 generations of docs/results/structures")
                     + "; seconds with --rescore")
    p.add_argument("--generations", default="step:100",
                   help="generations whose elites and best pairs are measured, each holding the elites (default "
                        "step:100: every 100th, as an export keeps them)")
    p.add_argument("--self-generations", default="step:1000",
                   help="generations of the relatives-against-others games, each holding the elites (default "
                        "step:1000: every 1,000th)")
    p.add_argument("--steps", type=positive_int, default=1000, help="steps per game (default 1000)")
    add_progress(p)
    p.add_argument("--rescore", action="store_true",
                   help="decide the claims again by the current rule from OUT/structures.json (an earlier call on "
                        "the same runs), without replaying any game")
    return p


def structures_main(argv=None) -> int:
    return structures_command(structures_parser().parse_args(argv))


@guarded("tt-jax structures")
def structures_command(args) -> int:
    import json

    from tt_jax.turn_taking.analysis import structures

    if args.rescore:
        kept = args.out / "structures.json"
        if not kept.is_file():
            raise ConfigError(f"--rescore: no {kept}; run without --rescore first")
        result = json.loads(kept.read_text())
        measured = sorted(r["run"] for g in result["structures"].values() for r in g["runs"])
        if measured != sorted(str(path) for path in args.runs):
            raise ConfigError(f"--rescore: {kept} was measured on other runs than those given")
        result["tests"] = structures.tests(result["structures"])
        paths = common.write_results(args.out, "structures", result)
    else:
        runs = [open_run(path) for path in args.runs]
        result = structures.compare(runs, args.generations, args.self_generations, args.steps,
                                    lambda it, total, desc: progress(it, total, desc, not args.no_progress))
        # --rescore is how the command was asked, not what it measured (a rescore keeps these options)
        result["options"] = {k: v for k, v in options_record(args).items() if k != "rescore"}
        paths = common.write_results(args.out, "structures", result, structures.plot(result))
    write_atomic(args.out / "structures.md", structures.markdown(result))
    paths.append(args.out / "structures.md")
    for name, group in result["structures"].items():
        print(f"{name}: {len(group['runs'])} runs, genotypic diversity within "
              f"{np.median([r['genotypic']['within'] for r in group['runs']]):.2f}, behavioural "
              f"{np.median([r['behavioural_diversity'] for r in group['runs']]):.2f} (medians)")
    for name, test in result["tests"].items():
        print(f"{name}: {test['verdict']} (p = {test['p_corrected']:.3g} after Holm)")
    print("wrote " + ", ".join(map(str, paths)))
    return 0


def targets_parser() -> Parser:
    p = _runs_parser("tt-jax targets", "Measure the turn-taking targets of runs at one generation and export the best "
                     "pairs of chosen generations (a small .npz per run).", "targets.json and best_pairs_seed<N>.npz",
                     durations.takes("targets", "for two runs"))
    p.add_argument("--generation", type=non_negative_int, default=None,
                   help="generation to measure (default each run's last)")
    p.add_argument("--export", default="spread:8",
                   help="generations whose best pairs are exported (default spread:8: 8 evenly spaced)")
    return p


def targets_main(argv=None) -> int:
    return targets_command(targets_parser().parse_args(argv))


@guarded("tt-jax targets")
def targets_command(args) -> int:
    rows = []
    for path in args.runs:
        run = open_run(path)
        g = int(run.generations[-1]) if args.generation is None else args.generation
        select.parse_generations(str(g), run)  # refuses an unarchived generation
        rows.append(dict(run=str(path), **targets_.measure(run, g)))
        args.out.mkdir(parents=True, exist_ok=True)
        targets_.export_pairs(run, select.parse_generations(args.export, run),
                              args.out / f"best_pairs_seed{run.seed}.npz")
    targets_.write_summary(rows, args.out / "targets.json")
    for r in rows:
        print(f"seed {r['seed']} gen {r['generation']}: tp {r['turn_performance']:.3f} (0.5 first at "
              f"{r['first_generation_tp_0_5']}), noise-free {r['noise_free_switches']:.0f} switches, "
              f"share A {r['noise_free_turn_share_a']:.2f}")
    print(f"wrote {args.out / 'targets.json'}")
    return 0
