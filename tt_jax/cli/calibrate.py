"""`tt-jax calibrate SWEEP.json --seeds 0-3 --generations 300 --out DIR`: a calibration sweep."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import guarded, Parser, positive_int, ProgressBar, seed_list
from tt_jax.config import ConfigError
from tt_jax.turn_taking.analysis.calibration import load_sweep, markdown_table, run_variant


def parser() -> Parser:
    p = Parser(prog="tt-jax calibrate",
               writes=("OUT/VARIANT/seed<N>/ (a run folder per variant and seed) and OUT/calibration.json (each "
                       "variant's scores; kept and added to by later calls)"),
               takes=(f"the variants' evolutions: {durations.about(durations.evolve_generation())} a "
                      f"seed-generation at the paper's settings, end to end ({durations.evolve_measured()} on "
                      f"{durations.machine('memory_exact')}), less with the seeds of a variant in one program; then "
                      "seconds to score"),
               description="Evolve each variant of a sweep file on a few seeds and score "
               "the final best pairs by turn performance, role switches and turn share.")
    p.add_argument("sweep", type=Path, help="sweep file: {\"base\": {...}, \"variants\": {name: {...}}}")
    p.add_argument("--seeds", type=seed_list, default=[0, 1, 2, 3], help="seeds of every variant (default 0-3)")
    p.add_argument("--generations", type=positive_int, default=None,
                   help="generations per run (default: the sweep's base config)")
    p.add_argument("--out", type=Path, required=True, help="folder of the variants' run folders")
    p.add_argument("--only", default=None, help="comma-separated variant names to run (default all)")
    p.add_argument("--progress", action="store_true", help="progress bar per variant")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax calibrate",
         interrupted=lambda args: f"tt-jax calibrate: interrupted; run the same command again to resume "
                                  f"(results so far in {args.out / 'calibration.json'})")
def command(args) -> int:
    table = args.out / "calibration.json"
    _, variants = load_sweep(args.sweep)
    names = args.only.split(",") if args.only else list(variants)
    unknown = [n for n in names if n not in variants]
    if unknown:
        raise ConfigError(f"--only: no variant {unknown[0]!r} in {args.sweep}; known: {', '.join(variants)}")
    results = json.loads(table.read_text()) if table.exists() else {}
    for name in names:
        config = variants[name]
        if args.generations is not None:
            config = config.replace(ga={"generations": args.generations})
        bar = ProgressBar(enabled=args.progress)
        try:
            result = run_variant(name, config, args.seeds, args.out, on_generation=bar)
        finally:
            bar.close()
        args.out.mkdir(parents=True, exist_ok=True)
        # read again before writing: another calibrate.py may be running other variants (--only) of the sweep
        results = {**(json.loads(table.read_text()) if table.exists() else {}), name: result}
        table.write_text(json.dumps(results, indent=1))
        print(markdown_table({name: results[name]}), flush=True)
    print(markdown_table(results))
    print(f"results in {table}")
    return 0


def windows_parser() -> Parser:
    p = Parser(prog="tt-jax sweep-windows",
               writes="OUT/sweep_windows.json (every run's windows and each variant's summary) and OUT/front.png",
               takes=durations.takes("sweep_windows", "for a sweep of one run of 10,000 generations (it replays "
                                     "the best pair of every --every-th generation, 1,000 games of 1,000 steps)")
               + "; seconds with --rescore",
               description="Score every run of a calibration sweep's folder by windows of "
               "generations: turn-taking, both agents beating persistence, and both, of the sampled best pairs; "
               "with the trade-off front of the last 2,000 generations.")
    p.add_argument("sweep_out", type=Path, help="the sweep's --out folder (VARIANT/seed<N> run folders)")
    p.add_argument("--out", type=Path, required=True, help="folder of sweep_windows.json and front.png")
    p.add_argument("--window", type=positive_int, default=500, help="generations per window (default 500)")
    p.add_argument("--every", type=positive_int, default=10, help="sample every K-th generation (default 10)")
    p.add_argument("--steps", type=positive_int, default=1000, help="steps per game (default 1000)")
    p.add_argument("--generations", type=positive_int, default=None,
                   help="score each run's first N generations only, e.g. 5000 to score a sweep at its screening "
                        "length after some runs were extended (default: every generation of each run)")
    p.add_argument("--rescore", action="store_true",
                   help="take the runs' scores from OUT/sweep_windows.json (an earlier call) instead of the run "
                        "folders, and only summarise the variants again by the current rule (no games)")
    return p


def windows_main(argv=None) -> int:
    """`tt-jax sweep-windows SWEEP_OUT --out DIR`: every run of a sweep scored by windows (docs/calibration.md)."""
    return windows_command(windows_parser().parse_args(argv))


@guarded("tt-jax sweep-windows")
def windows_command(args) -> int:
    from tt_jax.run import archive
    from tt_jax.study import common
    from tt_jax.turn_taking.analysis import calibration

    if args.rescore:
        kept = args.out / "sweep_windows.json"
        if not kept.is_file():
            raise ConfigError(f"--rescore: no {kept} to summarise again; run without --rescore first")
        result = json.loads(kept.read_text())
        result["variants"] = calibration.by_variant(result["runs"])
        for name, v in result["variants"].items():
            print(f"{name}: target met on {v['runs_meeting_target']} of {v['runs']} seeds ({v['verdict']})")
        common.write_results(args.out, "sweep_windows", result)
        return 0
    if not args.sweep_out.is_dir():
        raise ConfigError(f"no sweep folder {args.sweep_out}; give the --out folder of tt-jax calibrate")
    runs = sorted(d for d in args.sweep_out.glob("*/seed*") if archive.is_run(d))
    if not runs:
        raise ConfigError(f"{args.sweep_out} holds no run folders VARIANT/seed<N>")
    result = dict(options=dict(window=args.window, every=args.every, steps=args.steps), runs=[])
    if args.generations is not None:
        result["options"]["generations"] = args.generations
    for path in runs:
        run = archive.open_run(path)
        have = int(run.generations[-1]) + 1
        if args.generations is not None and have < args.generations:
            raise ConfigError(f"{path} has {have} of the {args.generations} generations asked; finish it with "
                              f"tt-jax calibrate, or leave it out of {args.sweep_out}")
        samples = calibration.sample_best_pairs(run, args.every, args.steps, generations=args.generations)
        rows = calibration.score_windows(run, args.window, samples=samples)
        scored = args.generations or have
        result["runs"].append(dict(variant=path.parent.name, seed=run.seed, run=str(path),
                                   generations=scored, windows=rows,
                                   late=calibration.late_by_turn_taking(samples),
                                   meets_target=calibration.meets_target(rows)))
        late = rows[-4:]
        print(f"{path.parent.name} seed {run.seed}: {scored} generations; last 2,000: "
              f"turn-taking {sum(r['turn_taking'] for r in late) / len(late):.2f}, both predict "
              f"{sum(r['both_predict'] for r in late) / len(late):.2f}, both "
              f"{sum(r['both'] for r in late) / len(late):.2f}", flush=True)
    result["variants"] = calibration.by_variant(result["runs"])
    for name, v in result["variants"].items():
        print(f"{name}: target met on {v['runs_meeting_target']} of {v['runs']} seeds ({v['verdict']})")
    common.write_results(args.out, "sweep_windows", result, calibration.plot_front(result))
    print(f"results in {args.out / 'sweep_windows.json'}")
    return 0
