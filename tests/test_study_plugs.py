"""Every model's study plug against the one contract (tt_jax.study.plugs), as scikit-learn's common test runs every
estimator: turn-taking's, perceptual crossing's and the toy plugin's (tests/fixtures/toy_plugin, a model of
another package). Then the toy is studied end to end by the model-free flow (written, registered, evolved under
its plan, exported, measured and decided), a PCE study runs through `tt-jax study run` at smoke scale, and a
model without a plug, or a plug that lacks a required name, is refused in one line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import test_toy_model  # noqa: F401  (registers the toy plugin's task, as that module's tests need it too)
from conftest import assert_refused
from tt_jax import tasks
from tt_jax.config import ConfigError
from tt_jax.study import design, flow, plugs

from tt_line import LineMeeting  # the plugin's module, on the path test_toy_model puts it on

ROOT = Path(__file__).resolve().parents[1]

CONFIGS = {"turn_taking": {}, "perceptual_crossing": {"task": "perceptual_crossing"},
           "line_meeting": {"task": "line_meeting"}}


def one_arm_study(folder: Path, config, generations: int = 20) -> design.Study:
    return design.Study(folder=folder, name=folder.name, generations=generations, group_size=1, runs=str(folder / "r"),
                        exports=str(folder / "e"), results=str(folder / "results"), export_options="",
                        arms=(design.Arm("x", config, tuple(range(300, 308))), design.Arm("y", config,
                                                                                          tuple(range(308, 316)))))


@pytest.mark.parametrize("task", sorted(CONFIGS))
def test_every_models_plug_meets_the_one_contract(task, tmp_path):
    plug = plugs.of(tasks.study_plug(task))
    claims = plug.paper_claims()
    assert claims, f"{task}: a plug's catalog holds at least one claim"
    for name, spec in claims.items():
        assert spec["kind"] in ("occurs", "effect") and spec["direction"] in (1, -1), name
        assert isinstance(spec["null"], float) and isinstance(spec["paper"], str) and "measure" in spec
        assert spec["band"] is None or spec["band"] > 0
    for name, (text, value) in plug.MEASURES.items():
        assert isinstance(text, str) and text and callable(value), name
    study = one_arm_study(tmp_path / "s", CONFIGS[task])
    measure = sorted(plug.MEASURES)[0]
    rows = [dict(name="c", kind="comparison", family="f", measure=measure, arms=["x", "y"], direction=1, band=0.1),
            dict(name="p", kind="paper", family="g", claim=sorted(claims)[0], arm="x")]
    plan = plug.plan_template("t", 20, {"f": "primary", "g": "primary"}, rows, None, document="d")
    full = flow.with_design(study, plan)
    flow.check(study, full, plug)  # the template's plan is one the flow accepts as it stands
    assert plug.needs(full) in plug.LEVELS
    assert isinstance(plug.measure_text(measure, full), str)
    assert isinstance(plug.claim_text(sorted(claims)[0], full, claims[sorted(claims)[0]]["measure"]), str)
    assert all(len(panel) == 2 for panel in plug.CURVES)
    assert isinstance(plug.used_seeds(), dict) and isinstance(plug.export_options(20), str)


def test_a_plug_without_a_required_name_and_a_model_without_a_plug_are_one_line(tmp_path, monkeypatch, capsys):
    import types

    from tt_jax.cli.new_study import main as new_study

    half = types.ModuleType("half_plug")
    half.paper_claims = lambda: {}
    with pytest.raises(ConfigError, match="half_plug lacks MEASURES, needs, LEVELS, measure, view, claim"):
        plugs.of(half)

    class Plugless(LineMeeting):
        name, study_plug = "line_without_a_plug", None

    monkeypatch.setitem(tasks._loaded, Plugless.name, Plugless())  # registered for this test alone
    monkeypatch.chdir(tmp_path)
    plugless = '{"task": "line_without_a_plug"}'
    arms = ["--generations", "20", "--arm", "a", "0-3", plugless, "--arm", "b", "4-7", plugless,
            "--compare", "final_best_fitness", "b", "above", "a", "0.05"]
    assert_refused(new_study, ["studies/none", *arms], "'line_without_a_plug' has no study plug", capsys, tmp_path)
    pce = '{"task": "perceptual_crossing"}'
    mixed = ["--generations", "20", "--arm", "a", "0-3", pce, "--arm", "b", "4-7",
             "--compare", "final_best_fitness", "b", "above", "a", "0.05"]
    assert_refused(new_study, ["studies/mixed", *mixed],
                   "arms of different models (a: perceptual_crossing, b: turn_taking)", capsys, tmp_path)
    assert tasks.study_plug("turn_taking").__name__ == "tt_jax.turn_taking.study.plug"
    assert tasks.study_plug("perceptual_crossing").__name__ == "tt_jax.pce.study.plug"


@pytest.mark.slow
def test_the_toy_model_is_studied_by_the_same_flow(tmp_path, monkeypatch, capsys):
    """The toy plugin, a model of another package with a plug of a few names: a study of it is written by
    new-study, registered, its seeds evolved under the registered plan and exported, then measured and decided by
    `tt-jax study`: the pair meets on every seed (reproduced), and the comparison of two identical arms is not."""
    from tt_jax.cli.new_study import main as new_study
    from tt_jax.cli.register import main as register
    from tt_jax.cli.study import main as study_main
    from tt_jax.run.archive import open_run
    from tt_jax.run.evolve import evolve_many
    from tt_jax.run.export import write_export
    from tt_jax.study.plan import registered

    monkeypatch.chdir(tmp_path)
    toy = '{"task": "line_meeting"}'
    assert new_study(["studies/toy", "--generations", "30", "--arm", "a", "300-305", toy, "--arm", "b", "306-311",
                      toy, "--paper", "they_meet", "a", "--compare", "final_closeness", "b", "above", "a", "0.05",
                      "--hypothesis", "final_closeness_b_vs_a", "the same config: a check"]) == 0
    assert register(["studies/toy", "--no-power", "a test of the machinery", "--underpowered"]) == 0
    study = design.load(Path("studies/toy"))
    plan = dict(plan=str(study.plan), plan_sha256=registered(study.plan, "plan", study.plan)[1])
    for arm in study.arms:
        outs = [study.run_dir(arm.name, s) for s in arm.seeds]
        evolve_many(outs, config=tasks.config_from_dict(arm.config), seeds=list(arm.seeds),
                    generations=study.generations, plan=plan)
        for s, out in zip(arm.seeds, outs):
            write_export(open_run(out), Path(study.export_dir(arm.name, s)))
    capsys.readouterr()
    assert study_main(["studies/toy", "--no-progress"]) == 0
    result = json.loads(Path(study.results, "results.json").read_text())
    words = {r["name"]: r["verdict"] for r in result["claims"]}
    assert words["they_meet_a"] == "reproduced", result["claims"]
    assert words["final_closeness_b_vs_a"] != "reproduced"
    page = Path(study.results, "index.html").read_text()
    assert "best fitness by arm" in page and "they_meet" in page  # the default curves, and the row


@pytest.mark.slow
def test_a_pce_study_runs_at_smoke_scale_through_study_run(tmp_path):
    """A perceptual-crossing study of two arms (4 trials of 200 steps, 8 genomes, 6 generations), written by
    new-study, registered, and run by `tt-jax study run`: every seed measured against its ghost and every row
    decided by the same rule, in the same files and page as a turn-taking study."""
    small = {"task": "perceptual_crossing", "pce": {"agent": {"num_neurons": 1},
                                                    "trials": {"num_steps": 200, "num_trials": 4}},
             "ga": {"population": 8, "structure": "same_genome"}}
    wide = json.loads(json.dumps(small))
    wide["ga"]["mutation_sigma"] = 0.2
    run = lambda *argv: subprocess.run([sys.executable, "-m", "tt_jax", *argv], cwd=tmp_path, capture_output=True,
                                       text=True, timeout=900)
    written = run("new-study", "studies/pce", "--generations", "6", "--arm", "narrow", "300-302", json.dumps(small),
                  "--arm", "wide", "303-305", json.dumps(wide), "--paper", "crossing_evolves", "narrow",
                  "--paper", "live_above_ghost", "narrow", "--compare", "live_minus_ghost", "wide", "above",
                  "narrow", "0.1", "--hypothesis", "live_minus_ghost_wide_vs_narrow", "a test of the machinery")
    assert written.returncode == 0, written.stderr
    registered_ = run("register", "studies/pce", "--no-power", "a test of the machinery", "--underpowered")
    assert registered_.returncode == 0, registered_.stderr
    assert "measured for ghost" in registered_.stdout  # the model's own timing
    done = run("study", "run", "studies/pce", "-c", "2", "--", "--config", "run_uncommitted=true")
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    results = tmp_path / "studies" / "pce" / "results"
    result = json.loads((results / "results.json").read_text())
    assert [r["name"] for r in result["claims"]] == ["live_minus_ghost_wide_vs_narrow", "crossing_evolves_narrow",
                                                     "live_above_ghost_narrow"]
    assert all(r["verdict"].startswith("inconclusive") for r in result["claims"])  # 3 seeds an arm decide nothing
    for s in range(300, 306):
        g = json.loads((results / f"seed{s}.json").read_text())["numbers"]["ghost"]
        assert g["unshifted_live"] == g["unshifted_ghost"]  # unshifted, a ghost game is the live game
        assert 0 <= g["overlap_live"] <= 1 and g["floor"] == pytest.approx(2 * 2 * 4 / 300)
    crossing = result["claims"][1]["per_seed"]
    assert all(v["effect"] == float(v["overlap_live"] > v["floor"]) for v in crossing.values())
    assert (results / "index.html").is_file() and (results / "forest.png").is_file()
    assert np.isfinite(result["claims"][1]["summary"])


def test_a_pce_plan_with_impossible_measures_is_refused_in_one_line(tmp_path):
    """The PCE plug checks what its measure reads: a shift > 0 (at 0 a ghost game is the live game), agent 0 or
    1 as the ghost, a number for the crossing performance."""
    plug = plugs.of(tasks.study_plug("perceptual_crossing"))
    study = one_arm_study(tmp_path / "s", CONFIGS["perceptual_crossing"])
    rows = [dict(name="p", kind="paper", family="g", claim="live_above_ghost", arm="x")]
    plan = flow.with_design(study, plug.plan_template("t", 20, {"g": "primary"}, rows, None))
    for change, words in (({"ghost_shift": 0.0}, "ghost_shift must be > 0"),
                          ({"ghost_agent": 2}, "ghost_agent is agent 0 or 1"),
                          ({"crossing_performance": "high"}, "crossing_performance is missing or not a number")):
        bad = dict(plan, measures=dict(plan["measures"], **change))
        with pytest.raises(ConfigError, match=words):
            flow.check(study, bad, plug)


def test_the_pce_claims_read_a_seed_as_registered():
    """A seed that crossed (its best pair overlaps the live partner above the floor) counts for crossing_evolves
    and gives live minus ghost; one that did not counts against crossing and leaves live_above_ghost undefined;
    a seed measured for its history alone holds no ghost trials and is refused, not read as 0."""
    from tt_jax.pce.study import claims

    plan = {"measures": {"ghost_shift": 20.0, "ghost_agent": 1, "crossing_performance": 0.8}}
    crossed = claims.Seed(dict(ghost=dict(overlap_live=0.3, overlap_ghost=0.1, floor=0.05)), plan)
    apart = claims.Seed(dict(ghost=dict(overlap_live=0.03, overlap_ghost=0.03, floor=0.05)), plan)
    assert claims.crossing_evolves(crossed)["effect"] == 1.0 and claims.crossing_evolves(apart)["effect"] == 0.0
    assert claims.live_above_ghost(crossed)["effect"] == pytest.approx(0.2)
    assert np.isnan(claims.live_above_ghost(apart)["effect"])
    assert claims.MEASURES["live_minus_ghost"][1](apart) != claims.MEASURES["live_minus_ghost"][1](apart)  # nan
    with pytest.raises(ConfigError, match="holds no ghost trials"):
        claims.live_above_ghost(claims.Seed(dict(ghost=None), plan))
