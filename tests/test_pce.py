"""The perceptual crossing model (tt_jax.pce) against the toolkit it is written from: its published runs replayed
pair by pair, and its sensor, CTRNN, genotype mapping and start positions checked by hand."""

import json
import math

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.cli.pce_replay import main as replay_main
from tt_jax.config import ConfigError
from tt_jax.pce.analysis import pubdata
from tt_jax.pce.batch.evaluate import evaluate_pairs
from tt_jax.pce.config import PCEParams
from tt_jax.pce.model import dynamics, trials
from tt_jax.turn_taking.config import NetworkParams
from tt_jax.turn_taking.model import network

from conftest import assert_refused

RUNS = sorted((f for f in pubdata.FIXTURE_DIR.iterdir() if f.name.endswith(".json")), key=lambda f: f.name)


# --- the cross-implementation check -------------------------------------------------------------------------


@pytest.mark.parametrize("path", RUNS, ids=[p.name.removesuffix(".json") for p in RUNS])
def test_published_runs_replay_to_the_recorded_performance(path):
    """Every pair of every published run (48 pairs x 30 trials x 2000 steps): |ours - recorded| <= 1e-12."""
    run = pubdata.load_run(path)
    result = pubdata.replay(run)
    assert len(result.ours) == 48 and result.ours.dtype == np.float64
    worst = np.abs(result.ours - result.recorded)
    assert worst.max() <= 1e-12, (run.name, worst.max(), int(worst.argmax()))


def test_three_published_runs_are_committed():
    names = [pubdata.load_run(p).name for p in RUNS]
    assert names == ["pub_data/CS1/pce_distance_min_1p_2a_3n_2o_self/seed_024",
                     "pub_data/CS1/pce_distance_min_1p_2a_4n_2o_self/seed_023",
                     "pub_data/CS2/pce_distance_min_2p_2a_1n_2o_noshuffle/seed_003"]


def test_recorded_performances_are_sorted_and_pairs_unsorted():
    """The stored performances are sorted best first; population_sorted_indexes maps them back to the pairs."""
    data = json.loads(RUNS[-1].read_text())
    run = pubdata.load_run(RUNS[-1])
    assert data["performances"] == sorted(data["performances"], reverse=True)
    best = data["population_sorted_indexes"][0]
    assert run.recorded[best] == data["performances"][0]
    assert np.array_equal(run.genotypes_a[best], data["population_unsorted"][0][best])
    assert np.array_equal(run.genotypes_b[best], data["population_unsorted"][1][best])


# --- the model by hand ---------------------------------------------------------------------------------------


def touch(pos, objects=(150.0, 150.0), **env):
    params = PCEParams.from_dict({"env": env})
    with jax.enable_x64(True):
        return np.asarray(dynamics.touch(jnp.array(pos, jnp.float64), jnp.array(objects, jnp.float64), params.env))


def test_sensor_touches_partner_within_width_on_the_ring():
    assert touch([10.0, 14.0]).tolist() == [1.0, 1.0]  # exactly `width` apart: touching (<=)
    assert touch([10.0, 14.000001]).tolist() == [0.0, 0.0]
    assert touch([298.0, 1.0]).tolist() == [1.0, 1.0]  # 3 apart across 0 / 300
    assert touch([0.0, 296.0]).tolist() == [1.0, 1.0]  # 4 apart the short way round
    assert touch([0.0, 295.9]).tolist() == [0.0, 0.0]


def test_sensor_touches_the_partners_shadow_only():
    # agent 1 at 100 casts its shadow at 25; agent 0 at 27 feels it, agent 1 feels no shadow of agent 0 (at 252)
    assert touch([27.0, 100.0]).tolist() == [1.0, 0.0]
    # a shadow that wraps: agent 1 at 50 -> shadow at 275; agent 0 at 278 feels it
    assert touch([278.0, 50.0]).tolist() == [1.0, 0.0]
    # its own shadow is never felt, even when it trails by less than the width
    assert touch([10.0, 200.0], shadow_delta=2.0).tolist() == [0.0, 0.0]
    assert touch([27.0, 100.0], no_shadow=True).tolist() == [0.0, 0.0]


def test_sensor_touches_only_its_own_object():
    assert touch([100.0, 200.0], objects=(102.0, 202.0)).tolist() == [1.0, 1.0]
    assert touch([100.0, 200.0], objects=(202.0, 102.0)).tolist() == [0.0, 0.0]  # each the other's object
    assert touch([100.0, 200.0], objects=(202.0, 102.0), objects_facing_agents=False).tolist() == [1.0, 1.0]
    assert touch([1.0, 200.0], objects=(299.0, 0.0)).tolist() == [1.0, 0.0]  # across 0 / 300


def test_ctrnn_euler_step_by_hand():
    """BrainCTRNN.euler_step: y' = y + h (1/tau) (-y + sum_i o_i W_ij + I_j); o' = 1 / (1 + exp(-g (y' + b)))."""
    y, o, inputs = [0.3, -1.2], [0.6, 0.1], [0.5, -0.25]
    W = [[2.0, -3.0], [4.0, 0.5]]
    tau, bias, gain, h = 1.5, -0.7, 1.0, 0.1
    expected_y = [y[j] + h * (1 / tau) * (-y[j] + o[0] * W[0][j] + o[1] * W[1][j] + inputs[j]) for j in range(2)]
    expected_o = [1 / (1 + math.exp(-gain * (v + bias))) for v in expected_y]
    with jax.enable_x64(True):
        ph = dynamics.Phenotype(*[None] * 10)._replace(tau=tau, bias=bias, gain=gain, weights=jnp.array(W, jnp.float64))
        new_y, new_o = dynamics.ctrnn_step(jnp.array(y, jnp.float64), jnp.array(o, jnp.float64),
                                        jnp.array(inputs, jnp.float64), ph, h)
        new_y, new_o = np.asarray(new_y), np.asarray(new_o)
    assert np.allclose(new_y, expected_y, rtol=0, atol=1e-15)
    assert np.allclose(new_o, expected_o, rtol=0, atol=1e-15)


def test_genotype_maps_onto_the_toolkit_structure():
    """gen_structure.build_structure(num_neurons=2): 20 genes; gene -1 -> low end, +1 -> high end, 0 -> middle."""
    params = PCEParams.from_dict({"agent": {"num_neurons": 2}}).agent
    assert dynamics.genotype_size(1) == 10 and dynamics.genotype_size(3) == 24 and dynamics.genotype_size(4) == 34
    g = np.zeros(dynamics.genotype_size(2))
    g[0], g[1] = 1.0, -1.0  # sensor gain [1, 10], sensor bias [-3, 3]
    g[2:4] = [0.5, -0.5]  # sensor weights [-8, 8]
    g[4], g[5] = -1.0, 1.0  # tau [1, 2], bias [-3, 3]
    g[6:10] = [0.25, 0.0, 0.0, 1.0]  # neural weights, row-major (from, to)
    g[10], g[11] = 0.0, 1.0  # motor gain [1, 10], motor bias [-3, 3]
    g[12:16] = [1.0, -1.0, 0.0, 0.5]  # motor weights [n, 2]
    with jax.enable_x64(True):
        ph = jax.tree.map(np.asarray, dynamics.phenotype(jnp.array(g), params))
    assert (ph.sensor_gain, ph.sensor_bias, ph.tau, ph.bias, ph.gain) == (10.0, -3.0, 1.0, 3.0, 1.0)
    assert ph.sensor_weights.tolist() == [4.0, -4.0]
    assert ph.weights.tolist() == [[2.0, 0.0], [0.0, 8.0]]
    assert (ph.motor_gain, ph.motor_bias) == (5.5, 3.0)
    assert ph.motor_weights.tolist() == [[8.0, -8.0], [0.0, 4.0]]


def test_start_positions_are_numpys_randomstate_agents_then_objects():
    params = PCEParams.from_dict({"trials": {"num_trials": 30, "sim_seed": 7}})
    s = trials.starts(params)
    rs = np.random.RandomState(7)
    assert np.array_equal(s.agents, rs.uniform(0, 300, (30, 2)))
    assert np.array_equal(s.objects, rs.uniform(0, 300, (30, 2)))
    assert s.reverse.tolist() == [[True, False]] * 30
    alternate = trials.starts(PCEParams.from_dict({"trials": {"num_trials": 6, "alternate_sides": True}}))
    assert alternate.reverse.tolist() == [[True, True], [True, False], [False, True], [False, False],
                                          [True, True], [True, False]]


def test_a_pair_that_never_moves_scores_its_start_distance():
    """Motor gains at their low end and both motors equal: no velocity, so DISTANCE = 1 - d / 150 per trial."""
    params = PCEParams.from_dict({"agent": {"num_neurons": 1}, "trials": {"num_steps": 20, "num_trials": 3},
                                  "performance": {"function": "DISTANCE", "aggregation": "MEAN"}})
    g = np.zeros((1, dynamics.genotype_size(1)))  # motor weights 0 -> both motors expit(bias) x gain: equal
    out = evaluate_pairs(params, g, g)
    s = trials.starts(params)
    d = np.abs(s.agents[:, 1] - s.agents[:, 0])
    expected = 1 - np.minimum(300 - d, d) / 150
    assert np.allclose(out.trials[0], expected, rtol=0, atol=1e-15)
    assert out.performance[0] == pytest.approx(expected.mean(), abs=1e-15)


# --- float64 stays inside PCE ---------------------------------------------------------------------------------


def test_pce_float64_does_not_leak_into_the_turn_taking_model():
    def turn_taking():
        genomes = network.random_genomes(jax.random.PRNGKey(0), 2, NetworkParams())
        return genomes.dtype, np.asarray(genomes)

    dtype_before, before = turn_taking()
    params = PCEParams.from_dict({"trials": {"num_steps": 10, "num_trials": 2}})
    g = np.zeros((2, dynamics.genotype_size(2)))
    out = evaluate_pairs(params, g, g)
    assert out.performance.dtype == np.float64
    dtype_after, after = turn_taking()
    assert dtype_before == dtype_after == jnp.float32
    assert np.array_equal(before, after)  # bitwise unchanged
    assert jnp.zeros(3).dtype == jnp.float32 and not jax.config.jax_enable_x64


# --- config and command line -----------------------------------------------------------------------------------


def test_config_round_trips_and_refuses_unknown_keys():
    params = PCEParams.from_dict({"agent": {"num_neurons": 3}, "performance": {"function": "DISTANCE"}})
    assert PCEParams.from_dict(params.to_dict()) == params
    with pytest.raises(ConfigError, match="unknown key pce.env.radius"):
        PCEParams.from_dict({"env": {"radius": 1}})
    with pytest.raises(ConfigError, match="must be one of"):
        PCEParams.from_dict({"performance": {"function": "MI"}})
    with pytest.raises(ConfigError, match="unknown simulation setting 'speed'"):
        PCEParams.from_toolkit({"speed": 1})
    sim = json.loads(RUNS[0].read_text())["simulation"]
    p = PCEParams.from_toolkit(sim)
    assert (p.env.length, p.env.width, p.env.shadow_delta, p.agent.step_size) == (300.0, 4.0, 75.0, 0.1)
    assert (p.trials.num_trials, p.trials.num_steps, p.performance.function) == (30, 2000, "DISTANCE")


def test_command_replays_a_fixture_folder(tmp_path, capsys):
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / RUNS[-1].name).write_text(RUNS[-1].read_text())
    out = tmp_path / "replay.json"
    assert replay_main([str(tmp_path / "runs"), "--out", str(out)]) == 0
    result = json.loads(out.read_text())["runs"]
    assert [r["pairs"] for r in result] == [48] and result[0]["max_abs_diff"] <= 1e-12
    assert "48 pairs" in capsys.readouterr().out
    data = json.loads(RUNS[-1].read_text())
    data["performances"][0] += 1e-9  # a recorded number that tt-jax cannot reproduce
    (tmp_path / "runs" / RUNS[-1].name).write_text(json.dumps(data))
    assert replay_main([str(tmp_path / "runs"), "--out", str(out)]) == 1
    assert json.loads(out.read_text())["runs"][0]["pairs_beyond_tolerance"] == 1


@pytest.mark.parametrize("content, words", [
    (None, "no fixture folder"),
    ("", "no published runs"),
    ("{", "is not valid JSON"),
    ('{"source": {}}', "missing key"),
    ("shape", "population_sorted_indexes must be a permutation"),
])
def test_command_refuses_bad_input(tmp_path, capsys, content, words):
    folder = tmp_path / "runs"
    if content is not None:
        folder.mkdir()
        if content == "shape":
            data = json.loads(RUNS[-1].read_text())
            data["population_sorted_indexes"][0] = data["population_sorted_indexes"][1]
            content = json.dumps(data)
        if content:
            (folder / "run.json").write_text(content)
    assert_refused(replay_main, [str(folder), "--out", str(tmp_path / "out.json")], words, capsys, tmp_path)
