"""`tt-jax pce-replay [FIXTURE_DIR]`: replay every pair of the PCE toolkit's published runs in tt-jax
(`tt_jax.pce.analysis.pubdata`) and compare with the performance the toolkit recorded for each."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import guarded, non_negative_float, Parser
from tt_jax.config import ConfigError


def parser() -> Parser:
    p = Parser(prog="tt-jax pce-replay", out_is_file=True,
               writes=("--out: one JSON of each published run's recorded and replayed performances and their largest "
                       "difference"),
               takes=durations.takes("pce_replay", "for the three published runs"),
               description="Replay the PCE toolkit's published runs (their final "
               "populations, every pair, every trial) in tt-jax in float64 and compare with the performances the "
               "toolkit recorded.")
    p.add_argument("fixtures", type=Path, nargs="?", default=None,
                   help="folder of the published runs' JSON files (default: the three shipped in the package, "
                   "tt_jax/data/pce_pub_data)")
    p.add_argument("--out", type=Path, default=Path("pce_replay.json"),
                   help="JSON file of the results (default: pce_replay.json)")
    p.add_argument("--tolerance", type=non_negative_float, default=1e-12,
                   help="largest |ours - recorded| that counts as agreement (default 1e-12)")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax pce-replay")
def command(args) -> int:
    from tt_jax.pce.analysis import pubdata  # jax only once the arguments are good

    named = args.fixtures if args.fixtures is not None else Path("tt_jax/data/pce_pub_data")  # as recorded
    runs = pubdata.load_runs(args.fixtures if args.fixtures is not None else pubdata.FIXTURE_DIR)
    if not args.out.parent.is_dir():
        raise ConfigError(f"no folder {args.out.parent} for --out")
    results = []
    for run in runs:
        r = pubdata.replay(run)
        worse = int((abs(r.ours - r.recorded) > args.tolerance).sum())
        results.append({"run": r.name, "pairs": len(r.ours), "max_abs_diff": r.max_abs_diff,
                        "pairs_beyond_tolerance": worse})
        print(f"{r.name}: {len(r.ours)} pairs, max |ours - recorded| = {r.max_abs_diff:.3g}"
              + (f", {worse} beyond {args.tolerance:g}" if worse else ""))
    args.out.write_text(json.dumps({"fixtures": str(named), "tolerance": args.tolerance,
                                    "runs": results}, indent=2) + "\n")
    bad = sum(r["pairs_beyond_tolerance"] for r in results)
    if bad:
        print(f"{bad} pair(s) differ by more than {args.tolerance:g}; results in {args.out}")
        return 1
    print(f"every pair within {args.tolerance:g}; results in {args.out}")
    return 0
