"""`tt-jax evidence RUN... --out DIR`: the section-4 claims measured on every sampled generation's best pair of
each run (or export) and pooled over the runs with statistics (`tt_jax.turn_taking.study.evidence`).

Writes DIR/seed<N>.json (one row of numbers per pair; kept and reused by a later call with the same options,
so a long measurement resumes seed by seed), DIR/evidence.json (every pooled number, with n, intervals and
tests, and the command's options) and figures DIR/labels.png, DIR/prediction.png and DIR/virtual_regular.png,
DIR/virtual_chaotic.png (section 4.3)."""

from __future__ import annotations

import json
import time
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import (
    add_progress,
    by_seed,
    guarded,
    non_negative_float,
    options_record,
    Parser,
    positive_int,
    progress,
)
from tt_jax.config import ConfigError
from tt_jax.run.archive import open_run, write_atomic
from tt_jax.run import select
from tt_jax.study import common
from tt_jax.turn_taking.study import claims, evidence


# what the page says in place of verdict words
VERDICTS = ("none here: the claims' verdicts are the confirmatory study's (docs/results/confirmatory/table.md, "
            "tt_jax.study.decision); these are the exploratory seeds' measurements")

def default_generations(run) -> str:
    """Every 100th generation from 0 to the run's last: 0-9999:100 for a 10,000-generation run, what a short run
    has for a short one."""
    return f"0-{int(run.generations[-1])}:100"


def parser() -> Parser:
    p = Parser(prog="tt-jax evidence",
               writes=("OUT/seed<N>.json per run (its sampled pairs' numbers; reused by a later call with the same "
                       "options), OUT/evidence.json (the claims: each seed's effect and the sign test), OUT/claims.md,"
                       " OUT/labels.png, OUT/prediction.png, OUT/virtual_regular.png and OUT/virtual_chaotic.png"),
               takes=(f"{durations.of('evidence_one_seed')} a run of 10,000 generations measured from nothing (100 "
                      f"sampled pairs), {durations.of('evidence')} for the 8 exploratory seeds when every per-seed "
                      f"file is reused; start-up included, on {durations.machine()}"),
               description="Measure the paper's section-4 claims on the best pair of every "
               "sampled generation of each run and pool them over the runs with statistics.")
    p.add_argument("runs", type=Path, nargs="+", help="run folders or exports (tt-jax export), one per seed")
    p.add_argument("--out", type=Path, required=True, help="folder of the results")
    add_progress(p)
    p.add_argument("--generations", default=None,
                   help="generations of each run, as for the analyses (default: every 100th from 0 to the run's "
                        "last, 0-9999:100 for a 10,000-generation run; each must be archived)")
    p.add_argument("--steps", type=positive_int, default=1000, help="steps per game (default 1000)")
    p.add_argument("--transient", type=positive_int, default=200, help="steps before the exponents (default 200)")
    p.add_argument(
        "--finite-time", default="340-1000", help="window A-B of the finite-time exponents (default 340-1000)"
    )
    p.add_argument("--lambda-threshold", type=non_negative_float, default=0.01,
                   help="exponent per step above which a turn-taking pair is chaotic (default 0.01)")
    p.add_argument("--noise-repeats", type=positive_int, default=8, help="noise seeds per level (default 8)")
    p.add_argument("--perturbation-repeats", type=positive_int, default=4,
                   help="random directions per section-4.3 case (default 4)")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax evidence")
def command(args) -> int:
    window = finite_time_window(args)
    listed = by_seed(args.runs, [open_run(r) for r in args.runs])
    paths, runs = [p for p, _ in listed], [r for _, r in listed]
    options = {k: v for k, v in options_record(args).items() if k not in ("runs", "out")}
    measured, perturbations, supplements = {}, {}, {}
    for path, run in progress(listed, len(runs), "seeds", not args.no_progress, "seed"):
        rows, perturbed, extra = seed_numbers(args, path, run, window, options)
        measured[run.seed], perturbations[run.seed], supplements[run.seed] = rows, perturbed, extra
    primary, pooled = pool_and_write(args, paths, runs, options, measured, perturbations, supplements)
    print_summary(args, primary, pooled)
    return 0


def finite_time_window(args) -> tuple[int, int]:
    """--finite-time as the window (A, B) of the finite-time exponents, 0 <= A < B <= --steps."""
    try:
        window = tuple(int(x) for x in args.finite_time.split("-"))
        if len(window) != 2 or not 0 <= window[0] < window[1] <= args.steps:
            raise ValueError
    except ValueError:
        raise ConfigError(f"--finite-time: expected A-B with 0 <= A < B <= --steps ({args.steps}), "
                          f"got {args.finite_time!r}") from None
    return window


def seed_numbers(args, path: Path, run, window: tuple[int, int], options: dict) -> tuple[list, dict, dict]:
    """One run's numbers: its sampled pairs' rows, section 4.3's perturbations and the supplement, each reused
    from OUT/seed<N>.json where that was measured with the same options from the same run path, else measured;
    the file is written again (atomically) when any of them was measured. Each is in canonical order
    (common.canonical), as read or as measured, so a later call reads what this one pooled."""
    spec = args.generations or default_generations(run)
    gens = select.parse_generations(spec, run)
    file = args.out / f"seed{run.seed}.json"
    kept = common.read_numbers(file)
    seed_options = dict(options, generations=spec)  # as resolved for this run
    supplement_options = dict(steps=args.steps, transient=args.transient, lambda_threshold=args.lambda_threshold,
                              rounding_epsilon=evidence.ROUNDING_EPSILON, evolution_noise_repeats=2)
    same = kept.get("options") == seed_options and kept.get("run") == str(path)
    start = time.perf_counter()
    done = []
    if same:
        rows = kept["pairs"]
    else:
        rows = common.canonical(evidence.measure_seed(run, gens, args.steps, args.transient, window,
                                                      args.lambda_threshold, noise_repeats=args.noise_repeats,
                                                      seed=run.seed))
        done.append("pairs")
    if same and "divergence_thresholds" in kept["perturbations"]:
        perturbed = kept["perturbations"]
    else:
        perturbed = common.canonical(evidence.measure_perturbations(run, rows, args.steps,
                                                                    repeats=args.perturbation_repeats,
                                                                    seed=run.seed))
        done.append("section 4.3")
    if same and kept.get("supplement", {}).get("options") == supplement_options:
        extra = kept["supplement"]
    else:
        extra = common.canonical(dict(options=supplement_options, **evidence.measure_supplement(
            run, rows, args.steps, args.transient, args.lambda_threshold, seed=run.seed)))
        done.append("supplement")
    if done:
        args.out.mkdir(parents=True, exist_ok=True)
        write_seed_file(file, path, seed_options, rows, perturbed, extra)
        print(f"seed {run.seed}: measured {', '.join(done)} of {len(rows)} pairs in "
              f"{time.perf_counter() - start:.0f} s", flush=True)
    else:
        print(f"seed {run.seed}: reused {file}", flush=True)
    return rows, perturbed, extra


def write_seed_file(file: Path, path: Path, seed_options: dict, rows: list, perturbed: dict, extra: dict) -> None:
    """OUT/seed<N>.json, one line per pair: the per-case arrays stay compact."""
    numbers = common.to_jsonable(dict(run=str(path), options=seed_options, perturbations=perturbed,
                                      supplement=extra))
    lines = ",\n".join(json.dumps(common.to_jsonable(r)) for r in rows)
    write_atomic(file, json.dumps(numbers)[:-1] + ', "pairs": [\n' + lines + "\n]}\n")


def pool_and_write(args, paths, runs, options: dict, measured: dict, perturbations: dict,
                   supplements: dict) -> tuple[dict, dict]:
    """The runs' numbers pooled into the claims (`primary`) and the pair-level statistics (`pooled`), written as
    OUT/evidence.json, OUT/claims.md and the figures."""
    pooled = evidence.pool(measured, args.lambda_threshold)
    pooled["perturbations"] = evidence.pool_perturbations(measured, perturbations)
    merged = {s: claims.merge(measured[s], supplements[s], perturbations[s]) for s in measured}
    coupling = claims.coupling_claims(merged, supplements)
    histories = {run.seed: run.history() for run in runs}
    primary = dict(
        verdicts=VERDICTS, claims=claims.section4(merged, coupling, histories), coupling=coupling,
        rounding=claims.rounding(merged), generation_by_label=claims.generation_by_label(merged),
        perturbation_secondary=claims.perturbation_secondary(pooled["perturbations"].get("rows", []), merged,
                                                             perturbations))
    common.write_results(args.out, "evidence", dict(runs=[str(r) for r in paths], options=options, **primary,
                                                    pair_level=pooled))
    write_atomic(args.out / "claims.md", claims.markdown_table(primary["claims"]) + "\n")
    common.write_figure(args.out, "labels", evidence.plot_labels(measured))
    common.write_figure(args.out, "prediction", evidence.plot_prediction(measured))
    for kind in ("regular", "chaotic"):
        common.write_figure(args.out, f"virtual_{kind}", evidence.plot_perturbation_curves(perturbations, kind))
    return primary, pooled


def print_summary(args, primary: dict, pooled: dict) -> None:
    """Each claim's count of seeds and sign test, then the pair-level labels in one line."""
    for c in primary["claims"]:
        print(f"{c['section']} {c['name']}: {c['k']} of {c['n']} seeds, sign test p = {c['p']:.3g}")
    lab = pooled["labels"]
    print(
        f"{lab['pairs']} pairs of {lab['seeds']} runs: turn-taking {lab['turn_taking']['k']}, of which chaotic "
        f"{lab['chaotic_among_turn_taking']['k']}; regular before chaotic: stratified p = "
        f"{pooled['order']['p']:.3g}; "
        f"both agents beat persistence on {pooled['prediction']['both_beat_persistence']['k']} pairs; "
        f"results in {args.out / 'evidence.json'}"
    )
