"""`tt-jax export RUN --out DIR`: a run's compact export (`tt_jax.run.export`), small enough to commit,
which every analysis opens wherever it opens a run folder."""

from __future__ import annotations

from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import guarded, Parser, positive_int
from tt_jax.run.archive import ArchiveError, open_run
from tt_jax.run.export import is_export, write_export


def parser() -> Parser:
    p = Parser(prog="tt-jax export",
               writes=("OUT/: export.json, config.json, metrics.jsonl and the kept generations' genomes (a run's "
                       "export, small enough to commit; every analysis opens it as it opens the run)"),
               takes=durations.takes("export", "for a 300-generation run"),
               description="Write a compact export of a run: metrics of every generation, the "
               "best pair of every --best-every-th generation and all elites of every --elites-every-th (each "
               "with the last).")
    p.add_argument("run", type=Path, help="run folder written by tt-jax evolve")
    p.add_argument("--out", type=Path, required=True, help="folder of the export (new, empty, or an earlier export)")
    p.add_argument(
        "--best-every", type=positive_int, default=10, help="best pair of every K-th generation (default 10)"
    )
    p.add_argument("--elites-every", type=positive_int, default=100,
                   help="all elites and fitness values of every K-th generation (default 100)")
    p.add_argument("--overwrite", action="store_true", help="replace an earlier export in --out")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax export")
def command(args) -> int:
    if is_export(args.run):
        raise ArchiveError(f"{args.run} is already an export; pass the run folder written by tt-jax evolve")
    run = open_run(args.run)
    info = write_export(run, args.out, args.best_every, args.elites_every, source=str(args.run),
                        overwrite=args.overwrite)
    size = sum(f.stat().st_size for f in args.out.iterdir()) / 1e6
    print(f"exported {info['generations']} generations of {args.run} to {args.out} ({size:.1f} MB)")
    return 0
