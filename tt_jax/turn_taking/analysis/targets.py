"""The turn-taking targets of a run, measured the same way for every seed, and the best pairs' genomes
exported so that anyone can replay them without the archive.

Targets (the calibration issue): the best pair's turn performance (noisy, as evolved, mean over the episode
lengths) reaches 0.5 — reported as the first generation at which its running mean over `window` generations
does — and the final best pair, in a noise-free game of 1,000 steps, switches roles at least 6 times with
neither agent above 70 % of the turn time.
"""

from __future__ import annotations

import json

import numpy as np

from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.config import Config

# The targets' test of a pair's noise-free game (the turn-taking issue): at least MIN_SWITCHES role switches,
# and neither agent holding more than MAX_SHARE of the turn time.
MIN_SWITCHES = 6.0
MAX_SHARE = 0.7


NOISY_REPEATS = 8  # noise seeds of the final pair's noisy games


def balanced(turn_share_a):
    """Neither agent holds more than MAX_SHARE of the turn time (works on arrays)."""
    return np.maximum(turn_share_a, 1 - np.asarray(turn_share_a)) <= MAX_SHARE


def takes_turns(switches, turn_share_a, min_switches: float = MIN_SWITCHES):
    """The targets' test: enough role switches, and balanced (works on arrays)."""
    return (np.asarray(switches) >= min_switches) & balanced(turn_share_a)



def measure(run, generation: int, window: int = 50, steps: int = 1000) -> dict:
    h = run.history()
    tp = h["pair_turn_performance"][: generation + 1]
    running = np.convolve(tp, np.ones(window) / window, mode="valid") if len(tp) >= window else np.array([])
    reached = np.flatnonzero(running >= 0.5)
    a, b = run.best_pair(generation)
    free = replay.best_pair_statistics(a, b, run.config, steps=steps)
    share = float(free.turn_share_a[0])
    noisy = replay.best_pair_statistics(a, b, run.config, steps, run.config.game.sensor_noise, NOISY_REPEATS)
    last = slice(max(0, generation + 1 - window), generation + 1)
    evolved_switches = float(np.mean(h["pair_switches"][last]))
    evolved_share = float(np.mean(h["pair_turn_share_a"][last]))
    return dict(
        seed=run.seed, generation=generation,
        turn_performance=float(np.mean(tp[-window:])),  # noisy, as evolved: mean of the last `window` generations
        window_generations=int(last.stop - last.start),  # the generations averaged: fewer in a shorter run
        first_generation_tp_0_5=int(reached[0] + window - 1) if len(reached) else None,
        noise_free_turn_performance=float(free.turn_performance[0]),
        noise_free_switches=float(free.switches[0]),
        noise_free_turn_share_a=share,
        noise_free_mean_hold=float(free.mean_hold[0]),
        # with the evolution's noise: the final pair's games of `steps` steps (NOISY_REPEATS noise seeds, means),
        # and the evolution's own games of the last `window` generations (metrics.jsonl, mean over T)
        noisy_switches=float(np.mean(noisy.switches)), noisy_turn_share_a=float(np.mean(noisy.turn_share_a)),
        noisy_turn_taking=float(np.mean(takes_turns(noisy.switches, noisy.turn_share_a))),  # fraction of the seeds
        evolved_switches=evolved_switches, evolved_turn_share_a=evolved_share,
        evolved_turn_taking=float(np.mean(takes_turns(h["pair_switches"][last], h["pair_turn_share_a"][last]))),
        tp_target=bool(len(reached)) if len(tp) >= window else None,  # undefined before one full window
        switch_target=bool(free.switches[0] >= MIN_SWITCHES),
        share_target=bool(balanced(share)),
    )


def export_pairs(run, generations, path) -> None:
    """The best pair of each generation, the config and the seed, in one small .npz (see load_pairs)."""
    pairs = [run.best_pair(g) for g in generations]
    np.savez_compressed(path, generations=np.asarray(generations), genomes_a=np.stack([a for a, _ in pairs]),
                        genomes_b=np.stack([b for _, b in pairs]), config=np.asarray(run.config.to_json()),
                        seed=np.asarray(run.seed))


def load_pairs(path) -> dict:
    """{'generations', 'genomes_a' [G, D], 'genomes_b' [G, D], 'config': Config, 'seed'} from export_pairs'
    file: replay with tt_jax.turn_taking.model.game.play(d['genomes_a'][i], d['genomes_b'][i], key, d['config'],
    1000)."""
    with np.load(path) as f:
        return dict(generations=f["generations"], genomes_a=f["genomes_a"], genomes_b=f["genomes_b"],
                    config=Config.from_json(str(f["config"])), seed=int(f["seed"]))


def write_summary(rows: list[dict], path) -> None:
    path.write_text(json.dumps(rows, indent=1))
