"""Calibration sweep: python scripts/calibrate.py SWEEP.json --seeds 0-3 --generations 300 --out DIR"""

import json
import sys
from pathlib import Path

from tt_jax.archive import ArchiveError
from tt_jax.calibration import load_sweep, markdown_table, run_variant
from tt_jax.config import ConfigError
from tt_jax.evolve import _Parser, _positive_int, _seed_list


def main(argv=None) -> int:
    p = _Parser(prog="calibrate.py", description="Evolve each variant of a sweep file on a few seeds and score "
                "the final best pairs by turn performance, role switches and turn share.")
    p.add_argument("sweep", type=Path, help="sweep file: {\"base\": {...}, \"variants\": {name: {...}}}")
    p.add_argument("--seeds", type=_seed_list, default=[0, 1, 2, 3], help="seeds of every variant (default 0-3)")
    p.add_argument("--generations", type=_positive_int, default=None,
                   help="generations per run (default: the sweep's base config)")
    p.add_argument("--out", type=Path, required=True, help="folder of the variants' run folders")
    p.add_argument("--only", default=None, help="comma-separated variant names to run (default all)")
    p.add_argument("--progress", action="store_true", help="progress bar per variant")
    args = p.parse_args(argv)
    try:
        _, variants = load_sweep(args.sweep)
        names = args.only.split(",") if args.only else list(variants)
        unknown = [n for n in names if n not in variants]
        if unknown:
            raise ConfigError(f"--only: no variant {unknown[0]!r} in {args.sweep}; known: {', '.join(variants)}")
        results = {}
        table = args.out / "calibration.json"
        if table.exists():
            results = json.loads(table.read_text())
        for name in names:
            config = variants[name]
            if args.generations is not None:
                config = config.replace(ga={"generations": args.generations})
            results[name] = run_variant(name, config, args.seeds, args.out, progress=args.progress)
            args.out.mkdir(parents=True, exist_ok=True)
            table.write_text(json.dumps(results, indent=1))
            print(markdown_table({name: results[name]}), flush=True)
    except (ConfigError, ArchiveError) as err:
        print(f"calibrate.py: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"calibrate.py: interrupted; run the same command again to resume (results so far in {table})",
              file=sys.stderr)
        return 130
    print(markdown_table(results))
    print(f"results in {table}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
