"""`scripts/calibrate.py SWEEP.json --seeds 0-3 --generations 300 --out DIR`: a calibration sweep."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax.analysis.calibration import load_sweep, markdown_table, run_variant
from tt_jax.cli.args import Parser, guarded, positive_int, seed_list
from tt_jax.cli.evolve import ProgressBar
from tt_jax.config import ConfigError


def main(argv=None) -> int:
    p = Parser(prog="calibrate.py", description="Evolve each variant of a sweep file on a few seeds and score "
               "the final best pairs by turn performance, role switches and turn share.")
    p.add_argument("sweep", type=Path, help="sweep file: {\"base\": {...}, \"variants\": {name: {...}}}")
    p.add_argument("--seeds", type=seed_list, default=[0, 1, 2, 3], help="seeds of every variant (default 0-3)")
    p.add_argument("--generations", type=positive_int, default=None,
                   help="generations per run (default: the sweep's base config)")
    p.add_argument("--out", type=Path, required=True, help="folder of the variants' run folders")
    p.add_argument("--only", default=None, help="comma-separated variant names to run (default all)")
    p.add_argument("--progress", action="store_true", help="progress bar per variant")
    args = p.parse_args(argv)
    table = args.out / "calibration.json"

    def body() -> int:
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
                results[name] = run_variant(name, config, args.seeds, args.out, on_generation=bar)
            finally:
                bar.close()
            args.out.mkdir(parents=True, exist_ok=True)
            table.write_text(json.dumps(results, indent=1))
            print(markdown_table({name: results[name]}), flush=True)
        print(markdown_table(results))
        print(f"results in {table}")
        return 0

    return guarded("calibrate.py", body, interrupted=f"calibrate.py: interrupted; run the same command again to "
                                                      f"resume (results so far in {table})")
