"""What a study of the perceptual-crossing model decides (docs/pce.md, "A study of perceptual crossing"): a seed's
measurement (its history, and its best pair against its live partner and against the partner's ghost,
`tt_jax.pce.analysis.ghost`), the claims of the paradigm's published runs a paper-claim row may name, and the
per-seed measures a comparison may name.

A seed is measured at its last generation, on its best elite pair (A_0, B_0: the archive keeps the elites best
first): the pair's trials as evolved (shift 0, where a ghost game is the live game, a check) and with the live
agent started `ghost_shift` ring units further on, against the live partner and against the ghost.
"""

from __future__ import annotations

import numpy as np

from tt_jax.config import ConfigError

# the paradigm's claims, as its published runs make them (Auvray, Lenay & Stewart 2009; Di Paolo, Rohde & Iizuka
# 2008; the PCE toolkit's CS2 run: docs/pce.md): each a registered spec as the turn-taking catalog's
CLAIMS = {
    "crossing_evolves": dict(
        name="crossing_evolves", section="PCE", family="PCE", kind="occurs",
        paper="evolution finds perceptual crossing: the pair comes to overlap on the ring (the toolkit's published "
              "CS2 run: best pair 0.946)",
        measure="occurs on a seed when its best pair at the last generation overlaps its live partner on more than "
                "the crossing floor's fraction of steps (twice the overlap of two bodies placed independently at "
                "random), mean over the trials",
        direction=1, null=0.5, band=None, defined="always"),
    "live_above_ghost": dict(
        name="live_above_ghost", section="PCE", family="PCE", kind="effect",
        paper="the pair tells its partner from the partner's ghost: started apart, it finds the live partner again "
              "and loses the ghost, which moves as the partner did but does not react",
        measure="the best pair's overlap with its live partner minus its overlap with the partner's ghost (fractions "
                "of steps, mean over the trials), the live agent started the plan's ghost_shift further on",
        direction=1, null=0.0, band=0.05, defined="the best pair overlaps its live partner above the crossing floor"),
}


class Seed:
    """One seed's measured numbers, as the claims and measures read them."""

    def __init__(self, data: dict, plan: dict):
        self.data, self.plan = data, plan
        self.ghost = data.get("ghost")

    @property
    def crossed(self) -> bool | None:
        """Whether the best pair overlaps its live partner above the crossing floor (None: not measured)."""
        g = self.ghost
        return None if g is None else g["overlap_live"] > g["floor"]


def _ghost_measured(view: Seed) -> dict:
    if view.ghost is None:
        raise ConfigError("a seed measured for its history alone holds no ghost trials; measure it again under the "
                          "plan (delete its results/seed<N>.json)")
    return view.ghost


def crossing_evolves(view: Seed) -> dict:
    g = _ghost_measured(view)
    return dict(effect=1.0 if view.crossed else 0.0, overlap_live=g["overlap_live"], floor=g["floor"])


def live_above_ghost(view: Seed) -> dict:
    g = _ghost_measured(view)
    effect = g["overlap_live"] - g["overlap_ghost"] if view.crossed else float("nan")
    return dict(effect=effect, overlap_live=g["overlap_live"], overlap_ghost=g["overlap_ghost"])


CLAIM_EFFECTS = {"crossing_evolves": crossing_evolves, "live_above_ghost": live_above_ghost}


def _final_fitness(view: Seed):
    final = view.data["final"]
    return (final["best_fitness_a"] + final["best_fitness_b"]) / 2


def _ghost_key(key):
    return lambda view: _ghost_measured(view)[key]


def _live_minus_ghost(view: Seed):
    return live_above_ghost(view)["effect"]


# name: (what it is, per-seed value of a seed's view; None or nan where undefined)
MEASURES = {
    "final_best_fitness": ("the best pair's performance at the last generation (metrics.jsonl; the config's "
                           "performance function and aggregation over trials)", _final_fitness),
    "crossing_generation": ("the first generation whose best performance reaches the plan's crossing_performance "
                            "(metrics.jsonl); undefined where none does",
                            lambda view: view.data["crossing_generation"]),
    "overlap_live": ("the best pair's overlap with its live partner (fraction of steps, mean over the trials), the "
                     "live agent started the plan's ghost_shift further on", _ghost_key("overlap_live")),
    "overlap_ghost": ("the best pair's overlap with the partner's ghost, as overlap_live", _ghost_key("overlap_ghost")),
    "live_minus_ghost": ("overlap_live - overlap_ghost of the best pair; undefined where it does not overlap its live "
                         "partner above the crossing floor", _live_minus_ghost),
}


def measure(run, plan: dict, *, level: str, bar=None) -> dict:
    """A seed's numbers: its last generation's fitness and the generation crossing is first reached (history),
    and, for level "ghost", its best pair's ghost trials (module docstring)."""
    from tt_jax.pce.analysis import ghost

    m = plan["measures"]
    h = run.history()
    best = (np.asarray(h["best_fitness_a"]) + np.asarray(h["best_fitness_b"])) / 2
    reached = np.flatnonzero(best >= m["crossing_performance"])
    numbers = dict(level=level, final=dict(generation=int(h["generation"][-1]),
                                           best_fitness_a=float(h["best_fitness_a"][-1]),
                                           best_fitness_b=float(h["best_fitness_b"][-1])),
                   crossing_generation=int(h["generation"][reached[0]]) if len(reached) else None, ghost=None)
    if bar is not None:
        bar.set_postfix_str("history")
        bar.update()
    if level == "ghost":
        g = int(run.generations[-1])
        a, b = run.elites(g)
        params = run.config.pce
        found = ghost.ghost_study(params, a[:1], b[:1], [0.0, float(m["ghost_shift"])], m["ghost_agent"])
        mean = lambda x, k: float(np.asarray(x)[0, k].mean())
        numbers["ghost"] = dict(generation=g, pair=0, shift=float(m["ghost_shift"]), ghost_agent=m["ghost_agent"],
                                floor=float(ghost.crossing_floor(params)),
                                overlap_live=mean(found.overlap_live, 1), overlap_ghost=mean(found.overlap_ghost, 1),
                                distance_live=mean(found.distance_live, 1),
                                distance_ghost=mean(found.distance_ghost, 1),
                                unshifted_live=mean(found.overlap_live, 0),
                                unshifted_ghost=mean(found.overlap_ghost, 0))
        if bar is not None:
            bar.set_postfix_str("ghost trials")
            bar.update()
    if bar is not None:
        bar.close()
    return numbers
