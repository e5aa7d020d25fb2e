"""The ghost study (tt_jax.pce.analysis.ghost): a ghost that replays an unchanged game is the live game; a ghost follows
its recording whatever the live agent does; the command refuses bad shifts."""

import dataclasses
import json

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from tt_jax.cli.pce_ghost import main as ghost_main
from tt_jax.pce.analysis import ghost, pubdata
from tt_jax.pce.model import dynamics, trials

from conftest import assert_refused


@pytest.fixture(scope="module")
def cs2():
    run = [r for r in pubdata.load_runs() if "CS2" in r.name][0]
    short = dataclasses.replace(run.params, trials=dataclasses.replace(run.params.trials, num_steps=300, num_trials=4))
    return run._replace(params=short)


def test_an_unchanged_ghost_game_is_the_live_game_and_a_moved_live_agent_loses_step_for_step_agreement(cs2):
    study = ghost.ghost_study(cs2.params, cs2.genotypes_a[:4], cs2.genotypes_b[:4], [0.0, 30.0])
    np.testing.assert_array_equal(study.overlap_live[:, 0], study.overlap_ghost[:, 0])
    np.testing.assert_allclose(study.distance_live[:, 0], study.distance_ghost[:, 0], rtol=0, atol=1e-12)
    assert study.overlap_live.shape == (4, 2, 4)
    # moved 30 units, the live partner and the ghost are different partners
    assert not np.array_equal(study.distance_live[:, 1], study.distance_ghost[:, 1])


def test_the_ghost_moves_as_recorded_whatever_the_live_agent_does(cs2):
    p = cs2.params
    start = trials.starts(p)
    with jax.enable_x64(True):
        ph = jax.vmap(dynamics.phenotype, in_axes=(0, None))(
            jnp.asarray(np.stack([cs2.genotypes_a[0], cs2.genotypes_b[0]])), p.agent)
        agents, objects, reverse = (jnp.asarray(x[0]) for x in start)
        live = dynamics.trial(ph, agents, objects, reverse, p)
        replay = ghost.trial_with_ghost(ph, agents, objects, reverse, p, 1, live[:, 1])
        np.testing.assert_array_equal(np.asarray(replay), np.asarray(live))  # unchanged: the live game itself
        moved = ghost.trial_with_ghost(ph, agents.at[0].add(30.0), objects, reverse, p, 1, live[:, 1])
        np.testing.assert_array_equal(np.asarray(moved[:, 1]), np.asarray(live[:, 1]))
        assert not np.allclose(np.asarray(moved[:, 0]), np.asarray(live[:, 0]))


@pytest.mark.parametrize("shifts", ["a,b", "-5", "nan"])
def test_the_command_refuses_bad_shifts(tmp_path, capsys, shifts):
    assert_refused(ghost_main, ["--shifts", shifts, "--out", str(tmp_path / "g.json")], "--shifts", capsys, tmp_path)


@pytest.mark.slow  # over 5 s on the 2-core machine: the full suite (CI) runs it, the fast loop does not
def test_the_command_takes_engine_runs_with_the_seed_as_the_unit(tmp_path, capsys):
    import json
    from pathlib import Path

    from tt_jax import tasks
    from tt_jax.run.evolve import evolve

    config = tasks.config_from_dict({"task": "perceptual_crossing",
                                     "pce": {"agent": {"num_neurons": 1}, "trials": {"num_steps": 80, "num_trials": 2}},
                                     "ga": {"population": 4, "elites": 2, "generations": 2}})
    runs = []
    for seed in (0, 1):
        runs.append(tmp_path / f"seed{seed}")
        evolve(runs[-1], config=config, seed=seed)
    out = tmp_path / "ghost.json"
    assert ghost_main(["--runs", *map(str, runs), "--shifts", "0,10", "--out", str(out)]) == 0
    result = json.loads(out.read_text())
    assert [r["pairs"] for r in result["runs"]] == [2, 2]  # each run's E elite pairs
    level = result["seed_level"]["10"]
    assert level["defined"] + len(level["undefined"]) == 2
    assert level["verdict"] == "inconclusive (too few seeds)"  # 2 runs can never reach significance
    assert "0" not in result["seed_level"]  # shift 0 is the check, not a measurement
    turn_taking = Path(__file__).parent / "fixtures" / "archive_two_populations"
    assert_refused(ghost_main, ["--runs", str(turn_taking), "--out", str(tmp_path / "g2.json")],
                   "is not a perceptual crossing run", capsys, tmp_path)


def test_the_seed_level_leaves_out_runs_whose_best_pair_never_crossed():
    from tt_jax.pce.analysis.ghost import crossing_floor, seed_level
    from tt_jax.pce.config import PCEParams

    floor = crossing_floor(PCEParams())
    assert floor == 2 * 2 * 4 / 300  # twice what two bodies 4 wide placed at random on a ring of 300 overlap
    row = lambda live, ghost: {"shifts": [{"best_pair_overlap_live": live, "best_pair_overlap_ghost": ghost}]}
    results = [dict(run=f"run{i}", **row(live, ghost)) for i, (live, ghost) in
               enumerate([(0.9, 0.3), (0.5, 0.1), (0.6, 0.2), (0.027, 0.02), (0.026, 0.026)])]
    level = seed_level(results, [20.0], [floor] * 5)["20"]
    assert level["runs_without_crossing"] == ["run3", "run4"] and level["effects"]["run3"] is None
    assert (level["k"], level["n"], level["undefined"]) == (3, 3, ["run3", "run4"])
    assert level["p"] == 1 / 4  # two-sided: 2 x (1/2)^3
    assert level["verdict"] == "inconclusive (too few seeds)"  # 3 defined runs: short of n_min = 6 for one shift


def test_rescoring_an_earlier_study_decides_it_again_from_its_own_numbers(tmp_path):
    """The committed 8-seed study: 5 runs crossed, all 5 overlap the live partner more at every shift; by the
    confirmatory rule (two-sided, Holm over the 3 shifts) 5 of 5 is p = 0.1875: too few seeds."""
    from tt_jax.cli.pce_ghost import main as ghost_main

    out = tmp_path / "rescored.json"
    assert ghost_main(["--rescore", "docs/results/pce/ghost_seeds.json", "--out", str(out)]) == 0
    level = json.loads(out.read_text())["seed_level"]
    assert sorted(level) == ["20", "5", "75"]
    assert all((r["k"], r["n"], r["m"]) == (5, 5, 3) for r in level.values())
    assert all(r["p_corrected"] == pytest.approx(3 * 2 / 32) for r in level.values())
    assert {r["verdict"] for r in level.values()} == {"inconclusive (too few seeds)"}


@pytest.mark.slow  # two runs' ghost studies at the CS2 settings (30 trials of 2,000 steps): about 5 s
def test_the_committed_seed_study_recomputes_from_the_committed_exports(tmp_path):
    """docs/results/pce/ghost_seeds.json comes from the exports docs/runs/pce/seed<N> by the page's command: a run
    that evolved crossing (seed 0) and one that did not (seed 3) give their committed numbers exactly."""
    committed = json.loads(open("docs/results/pce/ghost_seeds.json").read())
    runs = ["docs/runs/pce/seed0", "docs/runs/pce/seed3"]
    out = tmp_path / "ghost.json"
    assert ghost_main(["--runs", *runs, "--shifts", "0,5,20,75", "--ghost", "1", "--out", str(out)]) == 0
    again = {r["run"]: r for r in json.loads(out.read_text())["runs"]}
    kept = {r["run"]: r for r in committed["runs"]}
    assert set(again) == {
        "docs/runs/pce/seed0 (seed 0, generation 1999)",
        "docs/runs/pce/seed3 (seed 3, generation 1999)",
    }
    for name, r in again.items():
        assert r == kept[name]
