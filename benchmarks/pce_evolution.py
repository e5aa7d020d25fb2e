"""A whole PCE evolution through the engine: `tt_jax.run.evolve` (evaluation, GA, archive) on the published CS2
settings (config/models/pce_cs2.json: 48 aligned pairs x 30 trials x 2,000 steps, float64), timed per generation.

    python benchmarks/pce_evolution.py [--generations 20] [--seeds 1] [--config config/models/pce_cs2.json]

Generation 0 includes compiling; the figure is the median of the later generations' wall time between the
run loop's `on_generation` calls (evaluation, `ga.tell`, archiving every `checkpoint_every` = 10 generations,
in a temporary folder), and the projection to the published runs' 2,000 generations. Beside it, the toolkit's
whole loop per generation (pyevolver's `Evolution.run`, evaluation and GA), measured on this machine by
benchmarks/pce_vs_toolkit.py (tt_jax/data/benchmarks/pce_vs_toolkit.json), where that file has it: the two were
timed at different hours and the box's speed varies, so the ratio is indicative (the load averages are in
both files). Writes tt_jax/data/benchmarks/pce_evolution.json.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from common import machine, result_path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--generations", type=int, default=20)
    p.add_argument("--seeds", type=int, default=1, help="runs batched in one program (evolve_many)")
    p.add_argument("--config", type=Path, default=Path("config/models/pce_cs2.json"))
    args = p.parse_args()

    from tt_jax import tasks
    from tt_jax.run.evolve import evolve_many

    config = tasks.load_config(ROOT / args.config if not args.config.is_absolute() else args.config)
    stamps = []
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        outs = [Path(tmp) / f"seed{s}" for s in range(args.seeds)]
        start = time.perf_counter()
        evolve_many(outs, config=config, seeds=list(range(args.seeds)), generations=args.generations,
                    checkpoint_every=10, on_generation=lambda done, total, metrics: stamps.append(time.perf_counter()))
    load_after = os.getloadavg()
    per_generation = [b - a for a, b in zip(stamps, stamps[1:])]
    median = statistics.median(per_generation)
    result = dict(
        benchmark="pce_evolution", command=f"python benchmarks/pce_evolution.py --generations {args.generations} "
                                           f"--seeds {args.seeds} --config {args.config}",
        machine=machine(), load_average=dict(before=load_before, after=load_after),
        config=str(args.config), seeds=args.seeds, generations=args.generations,
        pairs_per_generation=config.ga.population * args.seeds, trials=config.pce.trials.num_trials,
        steps=config.pce.trials.num_steps,
        first_generation_s=stamps[0] - start, median_s_per_generation=median,
        min_s_per_generation=min(per_generation), max_s_per_generation=max(per_generation),
        projected_2000_generations_h=median * 2000 / 3600 / args.seeds)
    toolkit = ROOT / "tt_jax" / "data" / "benchmarks" / "pce_vs_toolkit.json"
    if toolkit.exists():
        t = json.loads(toolkit.read_text())["toolkit"]["evolution"]["seconds_per_generation"]
        result.update(toolkit_s_per_generation=t, toolkit_source="tt_jax/data/benchmarks/pce_vs_toolkit.json",
                      toolkit_settings="the published CS1 run (3 neurons, 48 self-paired pairs x 30 trials x 2,000 "
                                       "steps): the same number of pair-trial-steps as CS2, with 3 neurons for 1",
                      ratio_toolkit_over_engine=t / (median / args.seeds))
    # one seed: pce_evolution.json (the pages' rate); S seeds in one program: pce_evolution_<S>seeds.json (a study's
    # evolve jobs, tt_jax/pce/study/timing.py)
    out = result_path("pce_evolution" if args.seeds == 1 else f"pce_evolution_{args.seeds}seeds", "json")
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"{median:.3f} s per generation of {result['pairs_per_generation']} pairs "
          f"(first {result['first_generation_s']:.1f} s with compiling); 2,000 generations: "
          f"{result['projected_2000_generations_h']:.2f} h per run"
          + (f"; toolkit {result['toolkit_s_per_generation']:.0f} s per generation" if toolkit.exists() else ""))
    print(f"written to {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
