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

from tt_jax.cli import durations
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


def summarize(study, name: str, recorded) -> dict:
    """Per shift: the pairs' means over trials, live against ghost, and how many pairs lose the ghost; the same
    for the run's best pair (the highest performance the toolkit recorded), the evolved solution itself (the
    final population also holds its untested mutants)."""
    from scipy import stats

    rows = []
    for k, shift in enumerate(study.shifts):
        live, ghost = study.overlap_live[:, k].mean(-1), study.overlap_ghost[:, k].mean(-1)  # [pairs]
        d_live, d_ghost = study.distance_live[:, k].mean(-1), study.distance_ghost[:, k].mean(-1)
        diff = live - ghost
        test = stats.wilcoxon(live, ghost, alternative="greater") if np.any(diff != 0) else None
        best = int(np.argmax(recorded))
        rows.append(dict(shift=float(shift), overlap_live=float(live.mean()), overlap_ghost=float(ghost.mean()),
                         best_pair=best, best_pair_overlap_live=float(live[best]),
                         best_pair_overlap_ghost=float(ghost[best]),
                         best_pair_distance_live=float(d_live[best]), best_pair_distance_ghost=float(d_ghost[best]),
                         median_overlap_difference=float(np.median(diff)),
                         pairs_live_above_ghost=int((diff > 0).sum()), pairs_equal=int((diff == 0).sum()),
                         wilcoxon_p_within_run=None if test is None else float(test.pvalue),
                         distance_live=float(d_live.mean()), distance_ghost=float(d_ghost.mean()),
                         per_pair_overlap_live=[round(float(x), 6) for x in live],
                         per_pair_overlap_ghost=[round(float(x), 6) for x in ghost]))
    return dict(run=name, pairs=int(study.overlap_live.shape[0]), trials=int(study.overlap_live.shape[-1]),
                best_pair_recorded_performance=float(np.max(recorded)), shifts=rows)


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
        results.append(summarize(study, run.name, run.recorded))
        for row in results[-1]["shifts"]:
            print(f"{run.name} shift {row['shift']:g}: overlap {row['overlap_live']:.3f} live, "
                  f"{row['overlap_ghost']:.3f} ghost; {row['pairs_live_above_ghost']}/{len(run.genotypes_a)} "
                  "pairs above with the live partner")
    floors = [crossing_floor(run.params) for run in runs]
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
                "seed_level": seed_level(results, args.shifts, floors),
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


def crossing_floor(params) -> float:
    """Twice the overlap of two bodies placed independently at random on the ring (they overlap when less than
    `width` apart: a fraction 2 width / length of the time, 8/300 = 0.027 in the toolkit's settings). A best pair
    that overlaps its live partner no more than this has not evolved crossing: there is no interaction for the
    ghost to disturb, and the effect is undefined for its run (as the rule's "seeds where the effect is defined")."""
    return 2 * (2 * params.env.width / params.env.length)


BAND = 0.05  # a negligible difference of two overlap fractions: the plan's band for fractions


def seed_level(results, shifts, floors) -> dict:
    """Per shift > 0: each run's best pair, overlap with the live partner minus overlap with the ghost, defined
    where that pair overlaps its live partner more than its run's `crossing_floor` (floors, one per run); then
    the confirmatory study's one rule (docs/preregistration.md, tt_jax.study.decision): k of n runs above 0
    (ties dropped), the median with its bootstrap interval, the two-sided sign test, Holm over the shifts and
    the verdict word."""
    from tt_jax.study import decision

    rows = []
    for k, shift in enumerate(shifts):
        if shift == 0:
            continue
        effects = {r["run"]: (row["best_pair_overlap_live"] - row["best_pair_overlap_ghost"]
                              if row["best_pair_overlap_live"] > floor else None)
                   for r, row, floor in zip(results, [r["shifts"][k] for r in results], floors)}
        rows.append(dict(name=f"{shift:g}", family="ghost shifts", null=0.0, band=BAND, effects=effects,
                         runs_without_crossing=[name for name, e in effects.items() if e is None],
                         **decision.summarise(effects, 1, null=0.0)))
    return {r["name"]: r for r in decision.decide(rows)}


def rescore(path: Path) -> dict:
    """An earlier ghost study's JSON with its seed-level block decided again by the current rule, from the
    per-run numbers it holds (no game is replayed)."""
    try:
        study = json.loads(path.read_text(encoding="utf-8"))
        results, floors = study["runs"], study["crossing_floor"]
        shifts = [row["shift"] for row in results[0]["shifts"]]
    except (OSError, ValueError, KeyError, IndexError, TypeError) as err:
        raise ConfigError(f"--rescore {path}: not a ghost study's JSON ({type(err).__name__}: {err})") from None
    return dict(study, seed_level=seed_level(results, shifts, floors))  # the rest as the study wrote it
