"""`tt-jax attractors RUN --generation G --out DIR`: the three-attractor figure of one pair (the addendum's
measure, docs/preregistration-addendum.md): its noise-free trails on each chase class and a noisy game's classes.

Writes DIR/attractors_seed<N>_g<G>.png and .json (what the panels show). One pair: about 10 s here."""

from __future__ import annotations

from pathlib import Path

from tt_jax import durations
from tt_jax.cli.args import guarded, Parser
from tt_jax.run.archive import open_run
from tt_jax.study import common
from tt_jax.turn_taking.analysis import attractors
from tt_jax.turn_taking.study import confirmatory


def parser() -> Parser:
    p = Parser(prog="tt-jax attractors",
               writes='OUT/attractors_seed<N>_g<G>.png and OUT/attractors_seed<N>_g<G>.json',
               takes=durations.takes("attractors", "for one pair"),
               description="One pair's attractors (the addendum's measure): a figure of its "
               "noise-free trails on each chase class and of a noisy game's class over time.")
    p.add_argument("run", type=Path, help="a run folder or export")
    p.add_argument("--generation", type=int, required=True, help="the generation whose best pair is drawn")
    p.add_argument("--out", type=Path, required=True, help="folder of the PNG and JSON")
    p.add_argument("--addendum", type=Path, default=confirmatory.ADDENDUM,
                   help=f"the registered addendum whose measure is drawn (default {confirmatory.ADDENDUM})")
    p.add_argument("--plan", type=Path, default=confirmatory.PLAN, help=f"its plan (default {confirmatory.PLAN})")
    return p


def main(argv=None) -> int:
    return command(parser().parse_args(argv))


@guarded("tt-jax attractors")
def command(args) -> int:
    addendum = confirmatory.load_addendum(args.addendum, confirmatory.load_plan(args.plan))
    run = open_run(args.run)
    a, b = run.best_pair(args.generation)
    fig, numbers = attractors.pair_figure(a, b, run.config, addendum["measure"], run.seed,
                                          f"seed {run.seed}, generation {args.generation}: best pair")
    name = f"attractors_seed{run.seed}_g{args.generation}"
    path = common.write_figure(args.out, name, fig)
    common.write_results(args.out, name, dict(run=str(args.run), generation=args.generation,
                                             addendum_sha256=addendum["sha256"], **numbers))
    settled = ", ".join(f"{attractors.LABELS[c]} {v['starts']}" for c, v in numbers["noise_free"].items())
    print(f"{path}: settled starts: {settled}; noisy game: {numbers['noisy']['changes']} changes of chase class")
    return 0
