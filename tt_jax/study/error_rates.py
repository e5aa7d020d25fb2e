"""Both errors of the sequential rule, by simulation through the real decision code (`tt_jax.study.power`,
which decides each look with `tt_jax.study.decision`): what `tests/test_sequential.py` checks and what
docs/studies.md and docs/results.md quote.

    python -m tt_jax.study.error_rates --out docs/results/sequential_errors.json

- **false "reproduced"**: a true shift of 0 (normal arms, sd 1), looks 8/16/24, 10,000 studies a spending
  function; and the same looks each at the whole alpha, which the rule prevents;
- **false "no effect"**: a true shift on the band's edge (0.1): normal arms of sd 0.15 at the noise follow-up's
  looks 16/32/48 (10,000 studies), and tied, zero-inflated values at looks 8/16/24 (5,000), by the rule new plans
  register (level "look", the Moses interval) and, on the tied values, by the registered plans' rule (the 95 %
  interval at every look, edges inside; 2,000).
Each rate comes with its 95 % Clopper-Pearson upper limit and, for "no effect", the union bound
sum_k min(alpha_k, alpha / 2).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from tt_jax.study import decision, power, sequential, stats

ALPHA = 0.05
BAND = 0.1
ROW = [power.Row("shift", "f", "comparison", ("x", "y"), 1, band=BAND)]
AT_THE_LOOK = decision.NoEffect(level="look", interval_method="moses")  # what new plans register
REGISTERED = decision.NoEffect(level="fixed", interval_method="moses")  # the older plans' level and edges
SMALL_LOOKS = [8, 16, 24]
FOLLOW_UP_LOOKS = [16, 32, 48]


def null_normal(rng, n):
    return {"shift": (rng.normal(0, 1, n), rng.normal(0, 1, n))}


def shifted_normal(rng, n):
    return {"shift": (rng.normal(1.0, 1, n), rng.normal(0, 1, n))}


def edge_normal(rng, n):
    """X shifted by the band against Y, sd 0.15: about the spread of the follow-up's per-seed regular fractions."""
    return {"shift": (rng.normal(BAND, 0.15, n), rng.normal(0.0, 0.15, n))}


def edge_tied(rng, n):
    """Values on a 0.05 grid, about a third of them 0 (clipped): X is Y's distribution moved down by the band."""
    def one(size):
        return np.maximum(0.0, np.round(rng.normal(0.05, 0.08, size) / 0.05) * 0.05)
    return {"shift": (one(n) - BAND, one(n))}


def upper_limit(count: int, studies: int) -> float:
    return stats.proportion_upper(count, studies)


def rate(result: dict, word: str) -> dict:
    """A simulated rate of `word` ("reproduced or contradicted", or "no effect") with its count and upper limit."""
    studies = result["studies"]
    share = (result["reproduced"]["shift"] + result["contradicted"]["shift"] if word == "rejected" else
             result["no_effect"]["shift"])
    count = round(share * studies)
    return dict(word=word, rate=count / studies, count=count, studies=studies, upper_95=upper_limit(count, studies))


def false_rejection(spending: str, *, studies: int = 10_000, seed: int = 1) -> dict:
    alphas = sequential.look_alphas(SMALL_LOOKS, ALPHA, spending)
    result = power.simulate(ROW, null_normal, looks=SMALL_LOOKS, alphas=alphas, family_sizes={"f": 1}, studies=studies,
                            seed=seed, no_effect=AT_THE_LOOK)
    return dict(rate(result, "rejected"), looks=SMALL_LOOKS, spending=spending, shift=0.0, sd=1.0)


def every_look_at_alpha(*, studies: int = 10_000, seed: int = 1) -> dict:
    result = power.simulate(ROW, null_normal, looks=SMALL_LOOKS, alphas=[ALPHA] * 3, family_sizes={"f": 1},
                            studies=studies, seed=seed)
    return dict(rate(result, "rejected"), looks=SMALL_LOOKS, spending="none: alpha at every look", shift=0.0, sd=1.0)


def alternative(spending: str, *, studies: int = 2_000, seed: int = 2) -> dict:
    alphas = sequential.look_alphas(SMALL_LOOKS, ALPHA, spending)
    result = power.simulate(ROW, shifted_normal, looks=SMALL_LOOKS, alphas=alphas, family_sizes={"f": 1},
                            studies=studies, seed=seed,
                            no_effect=AT_THE_LOOK)
    return dict(looks=SMALL_LOOKS, spending=spending, shift=1.0, sd=1.0, studies=studies,
                power=result["reproduced"]["shift"], expected_seeds=result["expected_seeds"],
                stopped_at=result["stopped_at"])


def false_no_effect(draw, looks: list[int], *, rule: decision.NoEffect = AT_THE_LOOK, studies: int,
                    seed: int) -> dict:
    alphas = sequential.look_alphas(looks, ALPHA, "obrien-fleming")
    result = power.simulate(ROW, draw, looks=looks, alphas=alphas, family_sizes={"f": 1}, studies=studies, seed=seed,
                            no_effect=rule)
    return dict(rate(result, "no effect"), looks=looks, spending="obrien-fleming", band=BAND,
                level=rule.level, interval_method=rule.interval_method,
                union_bound=math.fsum(min(a, ALPHA / 2) for a in alphas) if rule.level == "look" else None,
                reproduced=result["reproduced"]["shift"], contradicted=result["contradicted"]["shift"])


def every_rate() -> dict:
    return dict(
        alpha=ALPHA,
        false_rejection={s: false_rejection(s) for s in ("obrien-fleming", "pocock")},
        every_look_at_alpha=every_look_at_alpha(),
        alternative={s: alternative(s) for s in ("obrien-fleming", "pocock")},
        false_no_effect=dict(
            normal_follow_up_looks=dict(false_no_effect(edge_normal, FOLLOW_UP_LOOKS, studies=10_000, seed=3),
                                        draw="normal, sd 0.15, X shifted by the band"),
            tied=dict(false_no_effect(edge_tied, SMALL_LOOKS, studies=5_000, seed=4),
                      draw="0.05 grid, clipped at 0, X moved down by the band"),
            tied_registered_rule=dict(false_no_effect(edge_tied, SMALL_LOOKS, rule=REGISTERED, studies=2_000, seed=4),
                                      draw="0.05 grid, clipped at 0, X moved down by the band"),
        ),
    )


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m tt_jax.study.error_rates", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, required=True, help="the JSON to write")
    args = p.parse_args(argv)
    numbers = dict(every_rate(), command=f"python -m tt_jax.study.error_rates --out {args.out}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(numbers, indent=1) + "\n")
    print(json.dumps(numbers["false_no_effect"], indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
