"""The trials' start positions and facing, on the host, exactly as the toolkit draws them.

Follows pce/simulation.py `Simulation.prepare_simulation` (one numpy legacy RandomState(sim_seed) per simulation:
first every trial's agents, then every trial's objects, each uniform on [0, env_length)) and
`Simulation.prepare_trial` (which agent has its motors reversed, i.e. faces out of the ring).
"""

from __future__ import annotations

import itertools
from typing import NamedTuple

import numpy as np

from tt_jax.pce.config import PCEParams


class Starts(NamedTuple):
    agents: np.ndarray  # [trials, 2] float64: agent positions at step 0
    objects: np.ndarray  # [trials, num_objects] float64
    reverse: np.ndarray  # [trials, 2] bool: True where that agent's velocity is negated (it faces out)


def starts(params: PCEParams) -> Starts:
    n, length = params.trials.num_trials, params.env.length
    rs = np.random.RandomState(params.trials.sim_seed)
    # the order of the two draws is the toolkit's: agents of all trials first, then objects
    agents = rs.uniform(low=0, high=length, size=(n, 2))
    objects = rs.uniform(low=0, high=length, size=(n, params.env.num_objects))
    if params.trials.alternate_sides:  # trial t takes the (t % 4)-th of (T,T), (T,F), (F,T), (F,F)
        combos = list(itertools.product([True, False], repeat=2))
        reverse = np.array([combos[t % 4] for t in range(n)], dtype=bool)
    else:  # the first agent faces out, the second in
        reverse = np.tile(np.array([True, False]), (n, 1))
    return Starts(agents, objects, reverse)
