"""The confirmatory study's plan and claims (tt_jax.turn_taking.study.confirmatory): the registered plan's hash
check, the claims on constructed seeds (labels at every threshold, matched windows, ties) decided by the one study
flow as it reads a catalog plan (tt_jax.study.flow), and the command on a tiny archive under a small registered
plan."""

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from tt_jax.config import ConfigError
from tt_jax.study.plan import sha256
from tt_jax.turn_taking.study import confirmatory

FIXTURE = Path(__file__).parent / "fixtures" / "archive_two_populations"


def decide(seeds: dict, plan: dict, addendum: dict | None = None, added: dict | None = None) -> dict:
    """The flow's decision of a catalog plan on measured seeds ({seed: numbers}), as studies/confirmatory reads
    the registered one: its seeds a set of the plan, and with an addendum each seed's addendum numbers beside."""
    from tt_jax.study import design, flow, plugs
    from tt_jax.turn_taking.study import plug

    names = sorted(seeds)
    study = design.Study(folder=Path("studies/test"), name="test", generations=plan["seeds"]["generations"],
                         group_size=1, runs="runs", exports="exports", results="results", export_options="",
                         arms=(design.Arm("default", {}, tuple(names)),), plan_file=Path("plan.json"),
                         plan_set="test", flat=True)
    read = dict(flow.catalog_design(study, dict(plan, seeds=dict(plan["seeds"], test=names))), sha256=plan["sha256"])
    if addendum is not None:
        read = flow.with_addendum(read, addendum, arm="default")
    measured = {s: dict(v, addendum=added[s]) if added and s in added else v for s, v in seeds.items()}
    return flow.analyse(study, read, measured, plug=plugs.of(plug))


def register(plan: dict, folder: Path, name: str = "plan") -> Path:
    """folder/NAME.json with its SHA-256 registered beside it (NAME.sha256): a plan, or an addendum."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.json"
    path.write_text(json.dumps(plan, indent=1))
    (folder / f"{name}.sha256").write_text(sha256(path) + "\n")
    return path


def test_the_committed_plan_is_the_registered_one_and_names_the_codes_claims():
    plan = confirmatory.load_plan()
    assert plan["sha256"] == (Path(confirmatory.PLAN).with_suffix(".sha256")).read_text().split()[0]
    assert plan["seeds"]["confirmatory"] == list(range(8, 32)) and plan["seeds"]["exploratory"] == list(range(8))
    tested = {c["name"] for c in plan["claims"] if c["kind"] != "not tested"}
    assert tested == set(confirmatory.CLAIMS)
    assert set(plan["families"]) == {c["family"] for c in plan["claims"] if c["family"]}


def test_a_plan_changed_after_registration_is_refused(tmp_path):
    path = register(json.loads(Path(confirmatory.PLAN).read_text()), tmp_path / "p")
    confirmatory.load_plan(path)  # registered: accepted
    changed = json.loads(path.read_text())
    changed["rule"]["alpha"] = 0.1
    path.write_text(json.dumps(changed, indent=1))
    with pytest.raises(ConfigError, match="not the registered plan"):
        confirmatory.load_plan(path)
    (tmp_path / "p" / "plan.sha256").unlink()
    with pytest.raises(ConfigError, match="no registered hash"):
        confirmatory.load_plan(path)


def test_the_committed_addendum_is_registered_for_the_plan_and_refused_on_change(tmp_path):
    plan = confirmatory.load_plan()
    addendum = confirmatory.load_addendum(confirmatory.ADDENDUM, plan)
    assert addendum["claim"]["name"] == "three_attractors" and addendum["claim"]["family"] not in plan["families"]
    path = register(json.loads(confirmatory.ADDENDUM.read_text()), tmp_path / "a", "addendum")
    confirmatory.load_addendum(path, plan)
    changed = json.loads(path.read_text())
    changed["measure"]["steps"] = 3000
    path.write_text(json.dumps(changed, indent=1))
    with pytest.raises(ConfigError, match="not the registered addendum"):
        confirmatory.load_addendum(path, plan)
    other = register({**changed, "plan_sha256": "0" * 64}, tmp_path / "b", "addendum")
    with pytest.raises(ConfigError, match="adds to the plan 000000000000"):
        confirmatory.load_addendum(other, plan)
    tested = register({**changed, "claim": {**changed["claim"], "name": "turn_taking_evolves"}}, tmp_path / "c",
                      "addendum")
    with pytest.raises(ConfigError, match="no untested claim 'turn_taking_evolves'"):
        confirmatory.load_addendum(tested, plan)


def test_the_addendums_row_is_decided_in_its_own_family():
    """three_attractors: occurs where a base pair has three attractors and transitions; decided by the occurs rule
    with m = 1, every other row's family and m unchanged; the existence reading counts pairs and seeds."""
    plan = small_plan()
    plan["sha256"] = "x"
    addendum = dict(json.loads(confirmatory.ADDENDUM.read_text()), sha256="y")
    seeds = {s: constructed_seed() for s in range(10)}

    def pairs(n_three):
        row = lambda three: dict(attractors=3 if three else 1, multistable=three, three_attractors=three,
                                 transitions=three, three_with_transitions=three,
                                 noisy={"0.02": dict(visited=["a_chases"])})
        return dict(pairs=[row(i < n_three) for i in range(5)])

    added = {s: pairs(2 if s == 0 else 0) for s in seeds}
    with_row = decide(seeds, plan, addendum, added)
    without = decide(seeds, plan)
    row = next(r for r in with_row["claims"] if r["name"] == "three_attractors")
    assert (row["family"], row["m"], row["n_min"], row["k"], row["n"]) == ("4.1 addendum", 1, 6, 1, 10)
    assert row["verdict"] == "contradicted"  # 1 of 10: p = 0.021, on the other side of one half
    assert row["per_seed"][0]["pairs"]["three_with_transitions"] == 2
    assert row["existence"]["pairs"]["three_with_transitions"] == 2 and row["existence"]["seeds"]["three"] == 1
    others = lambda result: [(r["name"], r.get("m"), str(r.get("p_corrected"))) for r in result["claims"]
                             if r["name"] != "three_attractors"]
    assert others(with_row) == others(without) and with_row["addendum_sha256"] == "y"
    with pytest.raises(ConfigError, match="lack the addendum's measure"):
        decide(seeds, plan, addendum, {0: added[0]})


def test_a_plan_naming_other_claims_is_refused(tmp_path):
    plan = json.loads(Path(confirmatory.PLAN).read_text())
    plan["claims"] = plan["claims"][1:]
    with pytest.raises(ConfigError, match="name different claims"):
        confirmatory.load_plan(register(plan, tmp_path / "p"))


# --- claims on a constructed seed -----------------------------------------------------------------------------

def small_plan() -> dict:
    plan = json.loads(Path(confirmatory.PLAN).read_text())
    plan["sha256"] = "test"
    plan["sampling"].update(window=100, half=500)
    plan["rule"].update(min_pairs=3, bootstrap_resamples=500)
    return plan


def replay(lam, switches=10.0, share=0.5):
    return dict(lam=[lam] * 5, switches=[switches] * 5, share=[share] * 5)


def constructed_seed(chaotic_shift=10.0, regular_shift=1.0, lam_chaotic=0.015) -> dict:
    """Dense pairs every 10th generation of 0-990: regular (lambda 0.001) below 300, chaotic (lambda_chaotic) from
    200, none turn-taking from 600; windows of 100: [200, 300) is the one matched window (5 of each label: the
    regular ones on generations 200-240, the chaotic on 250-290). Trail shifts differ by label only."""
    dense = {}
    for g in range(0, 1000, 10):
        if g < 250:
            dense[g] = replay(0.001)
        elif g < 600:
            dense[g] = replay(lam_chaotic)
        else:
            dense[g] = replay(0.5, switches=0.0)
    matched = {g: dict(trail_centre_shift=regular_shift if g < 250 else chaotic_shift, adaptability=0.2,
                       adaptability_noisy=0.2, broken_trail_virtual=g >= 250)
               for g in range(200, 300, 10)}
    base = [dict(generation=g, skill_a=0.1, skill_b=0.2, predicts=False, switch_ratio=None,
                 persistence_switch_ratio=None, noise_free_one_sided=False, closed_orbit=False, noise_induced=False,
                 adaptability_tt_a=g / 1000, adaptability_tt_b=g / 1000, broken_trail_virtual=True,
                 broken_trail_live=False) for g in range(0, 1000, 100)]
    tt = np.eye(10, dtype=int)
    return dict(dense=dense, base=base, matched=dict(pairs=matched, chase=[]),
                coupling=dict(turn_taking=tt.tolist(), genome_distance_b=np.ones((10, 10)).tolist()),
                unselected={g: dict(fraction=0.5, pairings=6) for g in range(0, 1000, 100)},
                history=dict(evolves_fraction=0.9, established_generation=200, generations=1000))


def test_claims_on_a_constructed_seed():
    plan = small_plan()
    seed = confirmatory.Seed(constructed_seed(), plan, 0.01)
    trails = confirmatory.CLAIMS["chaotic_trails_move_with_noise"](seed)
    assert trails["effect"] == pytest.approx(1.0)  # log10(10) - log10(1), the one matched window
    assert trails["pairs"] == dict(regular=5, chaotic=5, windows=1)
    breaks = confirmatory.CLAIMS["recording_breaks_chaotic_trail"](seed)
    assert breaks["effect"] == pytest.approx(1.0)
    assert confirmatory.CLAIMS["regular_before_chaotic"](seed)["effect"] > 0.4
    assert confirmatory.CLAIMS["turn_taking_established_late"](seed)["effect"] == pytest.approx(math.log10(0.1))
    assert confirmatory.CLAIMS["turn_taking_evolves"](seed)["effect"] == 1.0
    assert confirmatory.CLAIMS["adaptability_rises"](seed)["effect"] == pytest.approx(1.0)
    assert confirmatory.CLAIMS["new_couplings_worse"](seed)["effect"] == pytest.approx(1.0)
    assert confirmatory.CLAIMS["new_couplings_worse_than_unselected"](seed)["effect"] == pytest.approx(0.5)
    assert confirmatory.CLAIMS["live_partner_copes"](seed)["effect"] == pytest.approx(1.0)
    # base pairs take turns below 600 only: 5 early, 1 late (500)
    late = confirmatory.CLAIMS["both_predict_late"](seed)
    assert math.isnan(late["effect"]) and "1 late_turn_taking_pairs" in late["why"]


def test_labels_follow_the_threshold():
    """At lambda 0.02 the 'chaotic' pairs (lambda 0.015) are regular: no chaotic pair, no matched window, and
    every label row is undefined, with the reason."""
    seed = confirmatory.Seed(constructed_seed(), small_plan(), 0.02)
    assert set(seed.labels.values()) == {"regular", "no turn-taking"}
    for name in ("chaotic_trails_move_with_noise", "regular_before_chaotic", "chaotic_more_adaptable"):
        r = confirmatory.CLAIMS[name](seed)
        assert math.isnan(r["effect"]) and r["why"]


def test_the_majority_label_decides_over_the_rounding_replays():
    data = constructed_seed()
    data["dense"][200] = dict(lam=[0.001, 0.05, 0.05, 0.05, 0.001], switches=[10] * 5, share=[0.5] * 5)
    assert confirmatory.Seed(data, small_plan(), 0.01).labels[200] == "chaotic"


def test_the_flow_counts_ties_and_undefined_seeds_and_reads_every_threshold():
    from tt_jax.study import decided, flow

    plan = small_plan()
    seeds = {s: constructed_seed() for s in range(10)}
    seeds[0] = constructed_seed(chaotic_shift=1.0)  # no difference: a tie
    seeds[1] = constructed_seed(lam_chaotic=0.001)  # no chaotic pair: undefined
    result = decide(seeds, plan)
    row = next(r for r in result["claims"] if r["name"] == "chaotic_trails_move_with_noise")
    assert (row["k"], row["against"], row["ties"], row["undefined"]) == (8, 0, 1, [1])
    assert row["verdict"] == "reproduced"  # 8 of 8: p = 0.0078, x 5 in family 4.1 = 0.039
    assert set(row["readings"]) == {"0.005", "0.02"}
    assert row["readings"]["0.02"]["verdict"] == "inconclusive (too few seeds)" and row["reading_dependent"]
    assert next(r for r in result["claims"] if r["name"] == "three_attractors")["verdict"] == "not tested"
    table = flow.markdown_table(result)
    header_bars = table.splitlines()[0].count("|")
    assert all(line.replace("\\|", "").count("|") == header_bars for line in table.splitlines())
    earlier = dict(claims=[dict(name="chaotic_trails_move_with_noise", verdict="not reproduced", k=3, n=6),
                           dict(name="three_attractors", verdict="not tested", k=0, n=0)])
    assert "**reproduced**, threshold-dependent (λ 0.005: reproduced, 0.02: inconclusive (too few seeds))" in next(
        line for line in table.splitlines() if "`chaotic_trails_move_with_noise`" in line)
    compared = decided.comparison_table(result, [("earlier", earlier)], label="test")
    lines = {line.split(" | ")[1].rsplit(" (`", 1)[0]: line for line in compared.splitlines()[2:]}
    assert lines[row["paper"]].endswith("| not reproduced (3 of 6) | reproduced (8 of 8) | no |")
    assert lines[next(r["paper"] for r in result["claims"] if r["name"] == "three_attractors")].endswith(
        "| not tested | not tested | yes |")


@pytest.mark.slow  # over 5 s on the 2-core machine (compiles the replay's games)
def test_takes_turns_in_plays_the_games_replay_plays():
    """The measurement's games (evolution's layout, the batch trailing) give replay.play_pairs' switches and turn
    shares exactly, noise-free and with each repeat's noise."""
    import jax
    from tt_jax.turn_taking.analysis import targets
    from tt_jax.turn_taking.study.confirmatory_measure import takes_turns_in
    from tt_jax.turn_taking.batch import replay
    from tt_jax.turn_taking.model import network
    from conftest import tiny_config

    config = tiny_config()
    a = np.asarray(network.random_genomes(jax.random.PRNGKey(0), 6, config.network))
    b = np.asarray(network.random_genomes(jax.random.PRNGKey(1), 6, config.network))
    for amplitude, repeats in ((0.0, 1), (0.1, 3)):
        keys = np.asarray(jax.random.split(jax.random.PRNGKey(7), repeats))
        pair, rep = np.repeat(np.arange(6), repeats), np.tile(np.arange(repeats), 6)
        trace = replay.play_pairs(a[pair], b[pair], keys[rep], np.full(6 * repeats, amplitude, np.float32), config,
                                  80, record=False)
        stats = replay.pair_statistics(trace, config)
        switches, share = (x.reshape(6, repeats).mean(1) for x in (stats.switches, stats.turn_share_a))
        tt, measured = takes_turns_in(a, b, config, 80, amplitude, repeats, seed=7)
        np.testing.assert_array_equal(measured, switches)
        np.testing.assert_array_equal(tt, targets.takes_turns(switches, share))


# --- the command ------------------------------------------------------------------------------------------------

def tiny_plan(tmp_path) -> Path:
    plan = json.loads(Path(confirmatory.PLAN).read_text())
    plan["seeds"].update(confirmatory=[3], exploratory=[0], generations=6)
    plan["sampling"].update(base_step=1, dense_step=1, steps=60, transient=10, finite_time=[20, 60], window=2, half=3)
    plan["measures"].update(noise_levels=[0.0, 0.02, 0.1], noise_repeats=2, perturbation_times=[20],
                            perturbation_repeats=1, permutations=10, established_window=2, evolves_last=3,
                            established_reference=2)
    plan["rule"].update(min_pairs=1, bootstrap_resamples=200)
    return register(plan, tmp_path / "plan")


def tiny_addendum(plan: Path) -> Path:
    addendum = json.loads(confirmatory.ADDENDUM.read_text())
    addendum["plan_sha256"] = sha256(plan)
    addendum["measure"].update(headings=[0.0, 3.14], distances=[100.0], steps=60, transient=30, orbit_games=1,
                               orbit_max_period=10, noisy_repeats=1, noisy_steps=100, noisy_window=50)
    return register(addendum, plan.parent, "addendum")


@pytest.mark.slow
def test_the_command_measures_decides_reuses_and_refuses(tmp_path, capsys):
    from tt_jax.cli import main
    from conftest import assert_refused

    plan = tiny_plan(tmp_path)
    out = tmp_path / "out"
    argv = [str(FIXTURE), "--set", "confirmatory", "--out", str(out), "--plan", str(plan), "--addendum",
            str(tiny_addendum(plan))]
    assert main("confirm", argv) == 0
    result = json.loads((out / "results.json").read_text())
    assert result["plan_sha256"] == sha256(plan) and result["arms"] == {"default": [3]}
    seed = json.loads((out / "seed3.json").read_text())["numbers"]
    assert sorted(map(int, seed["dense"])) == list(range(6)) and len(seed["base"]) == 6
    assert all(len(v["lam"]) == 5 for v in seed["dense"].values())
    assert {r["verdict"] for r in result["claims"]} <= {"inconclusive (too few seeds)"}  # one seed
    added = json.loads((out / "attractors" / "seed3.json").read_text())
    assert added["addendum_sha256"] == result["addendum_sha256"] and len(added["numbers"]["pairs"]) == 6
    assert next(r for r in result["claims"] if r["name"] == "three_attractors")["per_seed"]["3"]["pairs"]["pairs"] == 6
    capsys.readouterr()
    assert main("confirm", argv) == 0 and capsys.readouterr().out.count("reused") == 2
    earlier = tmp_path / "evidence.json"
    earlier.write_text(json.dumps(dict(claims=[dict(name="turn_taking_evolves", verdict="reproduced", k=8, n=8)])))
    assert main("confirm", argv + ["--compare", str(earlier)]) == 0
    evolves = next(r for r in result["claims"] if r["name"] == "turn_taking_evolves")
    assert (f"| reproduced (8 of 8) | {evolves['verdict']} ({evolves['k']} of {evolves['n']}) | no |"
            in (out / "comparison.md").read_text())
    capsys.readouterr()  # the progress bars of the calls before
    assert_refused(lambda a: main("confirm", a), argv + ["--compare", str(tmp_path / "none.json")],
                   "no such file", capsys, out)
    (tmp_path / "broken.json").write_text('{"claims": [')
    assert_refused(lambda a: main("confirm", a), argv + ["--compare", str(tmp_path / "broken.json")],
                   "not a readable results JSON", capsys, out)
    # the matched pairs' outcomes (no pair of a random 6-generation run takes turns, so measured directly)
    from tt_jax.run.archive import open_run
    from tt_jax.turn_taking.study import confirmatory_measure

    outcomes = confirmatory_measure.matched_outcomes(open_run(FIXTURE), [0, 1, 2, 3], [0, 2, 4],
                                                     confirmatory.load_plan(plan))
    assert sorted(outcomes["pairs"]) == [0, 1, 2, 3]
    assert {"trail_centre_shift", "adaptability", "adaptability_noisy"} <= set(outcomes["pairs"][0])
    assert all(0 <= p["adaptability"] <= 1 for p in outcomes["pairs"].values())
    # windows of 2 generations: {0, 1} and {2, 3}, each pair of a window with the other: 4 couplings
    assert [(c["a_generation"], c["b_generation"]) for c in outcomes["chase"]] == [(0, 1), (1, 0), (2, 3), (3, 2)]
    assert_refused(lambda a: main("confirm", a), [str(FIXTURE), "--set", "exploratory", "--out", str(out), "--plan",
                                                  str(plan), "--addendum", argv[-1]],
                   "not in the plan's exploratory set", capsys, out)
    changed = json.loads(plan.read_text())
    changed["rule"]["alpha"] = 0.5
    plan.write_text(json.dumps(changed))
    assert_refused(lambda a: main("confirm", a), argv, "not the registered plan", capsys, out)


# --- the two seed sets as study folders -------------------------------------------------------------------------

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("name", ["confirmatory", "exploratory"])
def test_each_seed_set_is_a_study_folder_of_the_registered_catalog(name, monkeypatch):
    """studies/NAME reads the registered plan at its seed set (every claim a row, the addendum's in its own
    family), and the status reads the committed decision as final."""
    from tt_jax.study import design, flow, progress

    monkeypatch.chdir(ROOT)
    study = design.load(Path("studies") / name)
    plan = flow.load_plan(study, design.plug(study))
    registered = confirmatory.load_plan()
    assert list(study.seeds) == registered["seeds"][name] and study.generations == registered["seeds"]["generations"]
    assert [r["name"] for r in plan["claims"]] == [c["name"] for c in registered["claims"]]
    assert {r["kind"] for r in plan["claims"]} == {"paper"}  # the addendum measures the one untested claim
    assert next(r for r in plan["claims"] if r["name"] == "three_attractors")["family"] == "4.1 addendum"
    assert [r["name"] for r in plan["claims"] if r.get("readings")] == [
        c["name"] for c in registered["claims"] if c.get("labels")]
    assert study.export_dir("default", study.seeds[0]) == f"docs/runs/seed{study.seeds[0]}"
    report = progress.report(Path("studies") / name, cores=2)
    assert f"{len(study.seeds)} exported, {len(study.seeds)} measured" in report
    assert report.endswith("decided: nothing left to run")


def test_a_catalog_study_of_a_set_the_plan_lacks_or_of_other_seeds_is_refused(tmp_path, monkeypatch):
    from tt_jax.study import design, flow

    monkeypatch.chdir(ROOT)
    study = design.load(Path("studies/exploratory"))
    plug = design.plug(study)
    with pytest.raises(ConfigError, match="no seed set 'pilot'"):
        flow.load_plan(dataclasses.replace(study, plan_set="pilot"), plug)
    other = dataclasses.replace(study, arms=(design.Arm("default", {}, (0, 1, 2)),))
    with pytest.raises(ConfigError, match="the plan's exploratory set is seeds 0-7, the study runs 0-2"):
        flow.load_plan(other, plug)


def test_register_refuses_a_catalog_study_in_one_line(monkeypatch, capsys):
    from tt_jax.cli import main

    monkeypatch.chdir(ROOT)
    before = (ROOT / "tt_jax" / "data" / "confirmatory_plan.sha256").read_bytes()
    assert main("register", ["studies/confirmatory", "--check-only"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "reads the registered catalog tt_jax/data/confirmatory_plan.json" in err
    assert (ROOT / "tt_jax" / "data" / "confirmatory_plan.sha256").read_bytes() == before
