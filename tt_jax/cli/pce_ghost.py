"""`tt-jax pce-ghost [FIXTURE_DIR]` or `tt-jax pce-ghost --runs RUN...`: the ghost study
(`tt_jax.pce.analysis.ghost`) on every pair of the PCE toolkit's published runs, or on the elite pairs of tt-jax PCE
runs (one per seed) at their last generation: the live agent's start displaced by each --shifts, against its live
partner and against the partner's ghost (its recorded trail). With several runs, the seeds are the unit: k of
the n runs whose best pair evolved crossing (`crossing_floor`) that overlap their live partner more than the
ghost, the sign test and the verdict word (the confirmatory study's rule, tt_jax.study.decision).
`--rescore JSON` decides an earlier study's seed level again from its own numbers."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from tt_jax import durations
from tt_jax.cli.args import add_progress, guarded, Parser, progress
from tt_jax.config import ConfigError


def shift_list(text: str) -> list[float]:
    import argparse

    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected numbers separated by commas, e.g. 0,5,20,75; got {text!r}")
    if not values or any(not np.isfinite(v) or v < 0 for v in values):
        raise argparse.ArgumentTypeError(f"shifts must be finite and >= 0, got {text!r}")
    return values


def parser() -> Parser:
    p = Parser(prog="tt-jax pce-ghost", out_is_file=True,
               writes="--out: one JSON of every shift's overlaps and the decision rule's reading",
               takes=(f"{durations.of('pce_ghost')} for the published runs, {durations.of('ghost')} for the 8 "
                      f"exports of docs/runs/pce at the workflow's shifts; start-up included, on "
                      f"{durations.machine()}"),
               description="The ghost study on the PCE toolkit's published runs: each "
               "pair's live agent started SHIFT units further on, against the live partner and against the "
               "partner's recorded trail (the toolkit's ghost), in float64.")
    p.add_argument("fixtures", type=Path, nargs="?", default=None,
                   help="folder of the published runs' JSON files (default: the three shipped in the package, "
                   "tt_jax/data/pce_pub_data)")
    p.add_argument("--shifts", type=shift_list, default=[0.0, 5.0, 20.0, 75.0],
                   help="displacements of the live agent's start, ring units (default 0,5,20,75; 0 checks that "
                        "an unchanged ghost game is the live game)")
    p.add_argument("--ghost", type=int, choices=(0, 1), default=1, help="which agent is the ghost (default 1)")
    p.add_argument(
        "--runs",
        type=Path,
        nargs="+",
        default=None,
        metavar="RUN",
        help="tt-jax PCE run folders or exports (tt-jax evolve --config PCE.json, a config whose task is "
        "perceptual_crossing) instead of the published runs: each run's elite pairs at its last generation",
    )
    p.add_argument("--out", type=Path, default=Path("pce_ghost.json"), help="JSON file (default pce_ghost.json)")
    add_progress(p)
    p.add_argument("--rescore", type=Path, default=None, metavar="JSON",
                   help="decide an earlier study's seed-level block again by the current rule (no games), into --out")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax pce-ghost")
def command(args) -> int:
    from tt_jax.pce.analysis import ghost, pubdata  # jax only once the arguments are good

    if args.rescore is not None:
        rescored = dict(rescore(args.rescore),
                        seed_level_command=f"tt-jax pce-ghost --rescore {args.rescore} --out {args.out}")
        args.out.write_text(json.dumps(rescored, indent=1) + "\n")
        for shift, row in rescored["seed_level"].items():
            print(
                f"shift {shift}: {row['k']} of {row['n']} runs, p (Holm) = {row['p_corrected']:.3g}: "
                f"{row['verdict']}"
            )
        return 0
    if args.runs is not None and args.fixtures is not None:
        raise ConfigError("give either a fixture folder or --runs, not both")
    named = args.fixtures if args.fixtures is not None else Path("tt_jax/data/pce_pub_data")  # as given
    runs = (engine_runs(args.runs) if args.runs is not None else
            pubdata.load_runs(args.fixtures if args.fixtures is not None else pubdata.FIXTURE_DIR))
    if not args.out.parent.is_dir():
        raise ConfigError(f"no folder {args.out.parent} for --out")
    results = []
    for run in progress(runs, len(runs), "runs", not args.no_progress, "run"):
        study = ghost.ghost_study(run.params, run.genotypes_a, run.genotypes_b, args.shifts, args.ghost)
        results.append(ghost.summarize(study, run.name, run.recorded))
        for row in results[-1]["shifts"]:
            print(f"{run.name} shift {row['shift']:g}: overlap {row['overlap_live']:.3f} live, "
                  f"{row['overlap_ghost']:.3f} ghost; {row['pairs_live_above_ghost']}/{len(run.genotypes_a)} "
                  "pairs above with the live partner")
    floors = [ghost.crossing_floor(run.params) for run in runs]
    runs_losing = {str(s): sum(r["shifts"][k]["median_overlap_difference"] > 0 for r in results)
                   for k, s in enumerate(args.shifts)}
    best_losing = {str(s): sum(r["shifts"][k]["best_pair_overlap_live"] > r["shifts"][k]["best_pair_overlap_ghost"]
                               for r in results) for k, s in enumerate(args.shifts)}
    args.out.write_text(
        json.dumps(
            {
                "command": "tt-jax pce-ghost "
                + (f"--runs {' '.join(map(str, args.runs))} " if args.runs else "")
                + f"--shifts {','.join(f'{s:g}' for s in args.shifts)} "
                f"--ghost {args.ghost} --out {args.out}",
                "source": [str(r) for r in args.runs] if args.runs is not None else str(named),
                "ghost_agent": args.ghost,
                "runs": results,
                "crossing_floor": floors,
                "seed_level": ghost.seed_level(results, args.shifts, floors),
                "runs_with_median_pair_above_with_live_partner": runs_losing,
                "runs_whose_best_pair_overlaps_more_with_the_live_partner": best_losing,
                "n_runs": len(results),
            },
            indent=1,
        )
        + "\n"
    )
    print(f"results in {args.out}")
    return 0


def engine_runs(paths):
    """tt-jax PCE runs as `pubdata.PublishedRun` records: each run's E elite pairs (A_i, B_i) at its last
    generation, with their archived fitness standing for the recorded performance (the best pair first)."""
    from tt_jax.pce.analysis.pubdata import PublishedRun
    from tt_jax.pce.config import PCEConfig
    from tt_jax.run.archive import ArchiveError, open_run

    out = []
    for path in paths:
        run = open_run(path)
        if not isinstance(run.config, PCEConfig):
            raise ArchiveError(f"{path} is not a perceptual crossing run; pass runs made with a PCE config")
        if run.config.ga.structure != "same_genome":
            raise ArchiveError(f"{path}: only same_genome runs have their elite pairs archived as pairs")
        g = int(run.generations[-1])
        a, b = run.elites(g)
        out.append(PublishedRun(f"{path} (seed {run.seed}, generation {g})", run.config.pce, a, b,
                                run.fitness(g)[0][: len(a)]))
    return out


def rescore(path: Path) -> dict:
    """An earlier ghost study's JSON with its seed-level block decided again by the current rule, from the
    per-run numbers it holds (no game is replayed)."""
    try:
        study = json.loads(path.read_text(encoding="utf-8"))
        results, floors = study["runs"], study["crossing_floor"]
        shifts = [row["shift"] for row in results[0]["shifts"]]
    except (OSError, ValueError, KeyError, IndexError, TypeError) as err:
        raise ConfigError(f"--rescore {path}: not a ghost study's JSON ({type(err).__name__}: {err})") from None
    from tt_jax.pce.analysis import ghost

    return dict(study, seed_level=ghost.seed_level(results, shifts, floors))  # the rest as the study wrote it
