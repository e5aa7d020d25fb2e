"""replay.statistics: the games play_pairs plays, in evolution's layout, with the same statistics."""

import jax
import numpy as np
import pytest

from conftest import tiny_config
from tt_jax.turn_taking.batch import replay
from tt_jax.turn_taking.model import network


@pytest.mark.slow  # over 5 s on the 2-core machine (6.4 s)
def test_statistics_equal_play_pairs_game_for_game():
    """Noise-free and noisy, with a batch that does not divide the games (the last call wraps round)."""
    config = tiny_config()
    a = np.asarray(network.random_genomes(jax.random.PRNGKey(0), 7, config.network))
    b = np.asarray(network.random_genomes(jax.random.PRNGKey(1), 7, config.network))
    keys = np.asarray(jax.random.split(jax.random.PRNGKey(3), 7))
    for amplitude in (0.0, 0.1):
        expected = replay.pair_statistics(replay.play_pairs(a, b, keys, np.full(7, amplitude, np.float32), config,
                                                            90, record=False), config)
        got = replay.statistics(a, b, keys, amplitude, config, 90, batch=3)
        for name in replay.PairStatistics._fields:
            np.testing.assert_array_equal(getattr(got, name), getattr(expected, name), err_msg=name)
        assert np.ptp(got.mean_hold) > 0  # games that differ, not a row of zeros compared with itself
    other = replay.statistics(a, b, keys[::-1], 0.1, config, 90, 3)  # each game's noise is its key's
    assert not np.array_equal(np.stack(other), np.stack(got))
