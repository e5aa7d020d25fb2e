"""A study as data (docs/studies.md): the between-arm claim decided on constructed per-seed values, every bad
study or plan refused in one line at registration and when the workflow builds its jobs, a run without the
registered hash refused, and the smoke study (config/smoke_study) registered and run end to end through the
workflow: evolve, export, measure, decide, forest plot, and a second call that finds nothing to do."""

import json
import os
import shutil
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from conftest import assert_refused, run_smoke, smoke_files
from test_decision import enumerated_p
from tt_jax.cli.register import main as register
from tt_jax.cli.study import main as study_main
from tt_jax.config import ConfigError
from tt_jax.study import decision, design

ROOT = Path(__file__).resolve().parents[1]
SMOKE = ROOT / "config" / "smoke_study"
SNAKEMAKE = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "workflow" / "Snakefile")]


# --- the between-arm rule on constructed values -----------------------------------------------------------

def compare(x, y, direction=1, band=0.1, family_size=1, resamples=2000):
    xs = {i: v for i, v in enumerate(x)}
    ys = {100 + i: v for i, v in enumerate(y)}
    rows = [
        dict(
            name=f"r{i}",
            family="f",
            null=0.0,
            band=band,
            **decision.summarise_shift(xs, ys, direction=direction, resamples=resamples, seed=0),
        )
        for i in range(family_size)
    ]
    return decision.decide(rows)[0]


def test_the_shift_is_hodges_lehmann_and_the_test_mann_whitney():
    x, y = [0.9, 1.3, 1.1, 1.7, 1.2, 1.5, 1.0, 1.4], [0.2, 0.5, 0.1, 0.4, 0.7, 0.3, 0.0, 0.6]
    r = compare(x, y)
    assert r["summary"] == pytest.approx(np.median([a - b for a in x for b in y]))
    assert r["p"] == pytest.approx(2 / 12870)  # completely separated: 2 of the C(16, 8) relabellings as extreme
    assert r["p"] == pytest.approx(enumerated_p(x, y))
    assert r["method"] == "exact Mann-Whitney" and r["test"] == "two groups"


def test_a_shift_on_the_registered_side_is_reproduced_and_on_the_other_contradicted():
    high, low = [0.6, 0.7, 0.8, 0.65, 0.75, 0.9, 0.55, 0.85], [0.1, 0.2, 0.15, 0.3, 0.25, 0.05, 0.35, 0.22]
    assert compare(high, low)["verdict"] == "reproduced"
    assert compare(low, high)["verdict"] == "contradicted"
    assert compare(high, low, direction=-1)["verdict"] == "contradicted"


def test_no_effect_needs_the_interval_inside_the_band():
    rng = np.random.default_rng(1)
    x, y = 0.5 + rng.normal(0, 0.01, 8), 0.5 + rng.normal(0, 0.01, 8)
    r = compare(x, y, band=0.1)
    assert r["verdict"] == "no effect", r
    assert -0.1 <= r["interval"][0] <= r["interval"][1] <= 0.1
    assert compare(x, y, band=0.001)["verdict"] == "inconclusive"  # the same seeds, a band narrower than the spread


def test_seeds_pointing_both_ways_are_inconclusive():
    x, y = [0.1, 0.9, 0.3, 0.7, 0.5, 0.2, 0.8, 0.4], [0.6, 0.2, 0.8, 0.4, 0.1, 0.9, 0.3, 0.5]
    assert compare(x, y)["verdict"] == "inconclusive"


def test_too_few_seeds_in_the_smaller_arm():
    # completely separated arms: 3 against 3 (p = 2 / C(6, 3) = 0.1) can never reach significance, n_min is 4;
    # 4 against 4 (p = 2 / 70) can alone, but not in a family of 3 (x 3 = 0.086; n_min 5)
    assert compare([0.9, 0.8, 0.95], [0.1, 0.2, 0.15])["verdict"] == "inconclusive (too few seeds)"
    x, y = [0.9, 0.8, 0.95, 0.85], [0.1, 0.2, 0.15, 0.3]
    assert compare(x, y)["verdict"] == "reproduced"
    r = compare(x, y, family_size=3)
    assert r["n_min"] == decision.two_group_n_min(3) == 5
    assert r["p_corrected"] == pytest.approx(3 * 2 / 70)
    assert r["verdict"] == "inconclusive (too few seeds)", r


def test_ties_use_the_exact_permutation_test_and_undefined_seeds_leave_their_arm():
    x, y = [1.0, 1.0, 2.0, 3.0, None], [0.0, 1.0, 0.0, float("nan"), -1.0]
    r = decision.summarise_shift(dict(enumerate(x)), {10 + i: v for i, v in enumerate(y)}, resamples=500)
    assert (r["defined_x"], r["defined_y"], r["defined"]) == (4, 4, 4)
    assert r["undefined"] == [4, 13]
    assert r["method"] == "exact permutation of midranks (ties)"
    assert r["p"] == pytest.approx(enumerated_p([1, 1, 2, 3], [0, 1, 0, -1]))  # every one of C(8, 4) relabellings
    empty = decision.summarise_shift({0: None}, {1: 1.0}, resamples=10)
    assert np.isnan(empty["p"]) and np.isnan(empty["summary"]) and empty["defined"] == 0


# --- bad studies and plans -------------------------------------------------------------------------------

@pytest.fixture
def smoke(tmp_path, monkeypatch):
    """The smoke study copied to tmp/studies/smoke, with tmp as the working folder."""
    shutil.copytree(SMOKE, tmp_path / "studies" / "smoke")
    monkeypatch.chdir(tmp_path)
    return tmp_path / "studies" / "smoke"


def edit_yaml(folder: Path, change) -> None:
    import yaml

    data = yaml.safe_load((folder / "study.yaml").read_text())
    change(data)
    (folder / "study.yaml").write_text(yaml.safe_dump(data))


def edit_plan(folder: Path, change) -> None:
    plan = json.loads((folder / "plan.json").read_text())
    change(plan)
    (folder / "plan.json").write_text(json.dumps(plan, indent=1))


def first_comparison(plan) -> dict:
    return next(c for c in plan["claims"] if c["kind"] == "comparison")


BAD_STUDIES = {
    "an arm without seeds": (lambda d: d["arms"]["quiet"].pop("seeds"), "arms.quiet: 'seeds' is a required property"),
    "a range ending before its start": (lambda d: d["arms"]["quiet"].update(seeds="5-2"), "5-2 ends before it starts"),
    "an empty list of seeds": (
        lambda d: d["arms"]["quiet"].update(seeds=[]),
        "arms.quiet.seeds: [] should be non-empty",
    ),
    "two arms sharing a seed": (lambda d: d["arms"]["loud"].update(seeds="1-4"), "share no seed"),
    "an unknown field": (lambda d: d.update(generation=5), "('generation' was unexpected)"),
    "an impossible config": (
        lambda d: d["arms"]["quiet"].update(config={"game": {"sensor_noise": -1}}),
        "sensor_noise",
    ),
    "a wrong folder": (lambda d: d.update(study="studies/other"), "'study' must be the study's folder"),
}
BAD_PLANS = {
    "an unknown measure": (lambda p: first_comparison(p).update(measure="happiness"), "unknown measure 'happiness'"),
    "an unknown claim": (lambda p: p["claims"][-1].update(claim="robots_dream"), "unknown paper claim 'robots_dream'"),
    "a comparison naming a missing arm": (
        lambda p: first_comparison(p).update(arms=["loud", "silent"]),
        "arm 'silent' is not one of the study's arms",
    ),
    "a band of the wrong sign": (
        lambda p: first_comparison(p).update(band=-0.1),
        "claims.0.band: -0.1 is less than or equal",
    ),
    "a zero band": (lambda p: first_comparison(p).update(band=0), "claims.0.band: 0 is less than or equal"),
    "a direction of 0": (
        lambda p: first_comparison(p).update(direction=0),
        "claims.0.direction: 0 is not one of [1, -1]",
    ),
    "an unlisted family": (lambda p: first_comparison(p).update(family="other"), "not one of the plan's families"),
    "arms repeated with other seeds": (
        lambda p: p.update(arms={"quiet": {"seeds": [0, 1, 7]}, "loud": {"seeds": [3, 4, 5]}}, generations=60),
        "must be the plan's",
    ),
    "a last look short of the arms": (lambda p: p["sequential"].update(looks=[2, 4]), "the last look (4 seeds an arm)"),
    "looks out of order": (lambda p: p["sequential"].update(looks=[3, 2]), "increasing whole numbers"),
    "an unknown spending": (
        lambda p: p["sequential"].update(spending="haybittle"),
        "sequential.spending: 'haybittle' is not one of",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_STUDIES))
def test_a_bad_study_is_one_line_at_registration(case, smoke, capsys):
    change, words = BAD_STUDIES[case]
    edit_yaml(smoke, change)
    assert_refused(register, [str(smoke.relative_to(smoke.parents[1]))], words, capsys, smoke)
    assert not (smoke / "plan.sha256").exists()


@pytest.mark.parametrize("case", sorted(BAD_PLANS))
def test_a_bad_plan_is_one_line_at_registration(case, smoke, capsys):
    change, words = BAD_PLANS[case]
    edit_plan(smoke, change)
    assert_refused(register, ["studies/smoke", "--underpowered"], words, capsys, smoke)


def test_registration_writes_the_hash_once_and_refuses_a_changed_plan(smoke, capsys):
    assert register(["studies/smoke", "--underpowered"]) == 0
    sha = (smoke / "plan.sha256").read_text().split()[0]
    assert sha == design_sha(smoke)
    assert register(["studies/smoke"]) == 0 and "registered already" in capsys.readouterr().out
    edit_plan(smoke, lambda p: first_comparison(p).update(band=0.2))
    assert_refused(register, ["studies/smoke"], "re-register it with --amend", capsys, smoke)


def test_the_hash_covers_study_yaml_where_the_plan_takes_its_arms_from_it(smoke, capsys):
    assert register(["studies/smoke", "--underpowered"]) == 0
    edit_yaml(smoke, lambda d: d["arms"]["loud"].update(seeds="3-4,9"))  # a seed swapped after registration
    assert_refused(register, ["studies/smoke"], "is not the registered plan", capsys, smoke)
    assert_refused(study_main, ["studies/smoke"], "is not the registered plan", capsys, smoke)


def design_sha(folder: Path) -> str:
    """The registered hash, computed here from the bytes: plan.json and study.yaml, each after its name."""
    import hashlib

    return hashlib.sha256(b"plan.json\0" + (folder / "plan.json").read_bytes() + b"\0study.yaml\0"
                          + (folder / "study.yaml").read_bytes()).hexdigest()


def test_a_row_below_n_min_is_refused_unless_the_registration_says_so(smoke, capsys):
    assert_refused(register, ["studies/smoke"], "fewer seeds an arm (3) than their n_min (5, 5, 6)", capsys, smoke)
    assert not (smoke / "plan.sha256").exists()
    assert register(["studies/smoke", "--underpowered"]) == 0
    out = capsys.readouterr().out
    assert "| regular_fraction_loud_vs_quiet | 2 | 5, 5 |" in out and "time, on" in out, out
    plan = json.loads((smoke / "plan.json").read_text())
    assert plan["underpowered"] == ["regular_fraction_loud_vs_quiet", "turn_taking_fraction_loud_vs_quiet",
                                    "turn_taking_evolves_quiet"]
    assert (smoke / "plan.sha256").read_text().split()[0] == design_sha(smoke)  # recorded, then hashed


def test_a_plan_is_amended_before_data_and_refused_after(smoke, capsys):
    assert register(["studies/smoke", "--underpowered"]) == 0
    old = (smoke / "plan.sha256").read_text().split()[0]
    edit_plan(smoke, lambda p: first_comparison(p).update(band=0.2))
    assert register(["studies/smoke", "--underpowered", "--amend"]) == 0
    plan = json.loads((smoke / "plan.json").read_text())
    assert plan["amends"] == [old] and first_comparison(plan)["band"] == 0.2
    assert (smoke / "plan.sha256").read_text().split()[0] == design_sha(smoke) != old
    (smoke / "runs" / "quiet" / "seed0").mkdir(parents=True)  # now a seed has data
    edit_plan(smoke, lambda p: first_comparison(p).update(band=0.3))
    assert_refused(register, ["studies/smoke", "--underpowered", "--amend"], "a new study with fresh seeds", capsys,
                   smoke)


def test_an_arm_config_is_a_mapping_a_file_or_left_out(smoke, capsys):
    edit_yaml(smoke, lambda d: d["arms"]["quiet"].update(config=""))  # the default config, as the page says
    assert register(["studies/smoke", "--underpowered"]) == 0
    assert design.load(smoke.relative_to(smoke.parents[1])).arm("quiet").config == {}
    (smoke / "plan.sha256").unlink()
    edit_yaml(smoke, lambda d: d["arms"]["quiet"].update(config=5))
    assert_refused(register, ["studies/smoke", "--underpowered"], "arms.quiet.config: 5 is not of type",
                   capsys, smoke)
    edit_yaml(smoke, lambda d: d["arms"]["quiet"].update(config="no/such.json"))
    assert_refused(register, ["studies/smoke", "--underpowered"], "config file no/such.json does not exist", capsys,
                   smoke)


def test_registration_refuses_once_a_seed_has_run(smoke, capsys):
    (smoke / "runs" / "loud" / "seed4").mkdir(parents=True)
    assert_refused(register, ["studies/smoke", "--underpowered"], "seed 4 of arm 'loud' already has a run", capsys,
                   smoke)
    assert not (smoke / "plan.sha256").exists()


def test_an_export_without_the_registered_hash_is_refused(smoke, capsys):
    assert register(["studies/smoke", "--underpowered"]) == 0
    # a committed export of the default config, evolved under no plan, put where the study's seed 0 goes
    shutil.copytree(ROOT / "docs" / "runs" / "seed0", smoke / "exports" / "quiet" / "seed0")
    assert_refused(study_main, ["studies/smoke", "--seeds", "0", "--measure-only"],
                   "does not carry the registered plan's hash", capsys, smoke)


def dry_run(folder: Path, *extra, committed_only: bool = False):
    """The workflow's dry run on the smoke study in `folder` (its study.yaml runs it uncommitted, unless
    `committed_only` says otherwise on the command line)."""
    said = ["--config", "run_uncommitted=false"] if committed_only else []
    r = subprocess.run(SNAKEMAKE + ["--configfile", "studies/smoke/study.yaml", "-n", *extra, *said], cwd=folder,
                       capture_output=True, text=True, timeout=300)
    errors = [line for line in (r.stdout + r.stderr).splitlines() if "error" in line.lower()]
    return r.returncode, errors, r.stdout + r.stderr


@pytest.mark.slow
def test_the_workflow_refuses_a_bad_study_when_it_builds_its_jobs(smoke, capsys):
    root = smoke.parents[1]
    code, errors, out = dry_run(root)  # not registered yet
    assert code != 0 and errors == [errors[0]] and "no registered hash" in errors[0], out
    assert register(["studies/smoke", "--underpowered"]) == 0
    code, errors, out = dry_run(root, committed_only=True)  # registered, but the registration is not committed
    assert code != 0 and len(errors) == 1 and "is not in git history" in errors[0], out
    for command in (["init", "-q"], ["add", "studies/smoke"],
                    ["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "register studies/smoke"]):
        subprocess.run(["git", *command], cwd=root, check=True, capture_output=True)
    code, _, out = dry_run(root, committed_only=True)
    assert code == 0 and "evolve_quiet_0" in out, out
    code, _, out = dry_run(root)
    assert code == 0 and "evolve_quiet_0" in out and "evolve_quiet_1" not in out, out  # group_size 3: one job an arm
    code, _, out = dry_run(root, "--profile", str(ROOT / "tt_jax" / "workflow" / "profiles" / "slurm"))
    assert code == 0 and "evolve_quiet_1" in out and "evolve_loud_1" in out, out  # the profile: one seed a job
    # the study's seeds changed after registration: the hash covers study.yaml too
    edit_yaml(smoke, lambda d: d["arms"]["loud"].update(seeds="3,4,9"))
    code, errors, out = dry_run(root)
    assert code != 0 and len(errors) == 1 and "is not the registered plan" in errors[0], out
    assert not (root / "studies" / "smoke" / "runs").exists()


# --- the smoke study end to end -------------------------------------------------------------------------

@pytest.mark.slow
def test_the_smoke_study_runs_end_to_end_and_a_second_call_does_nothing(smoke_local):
    root, env, code, out = smoke_local
    smoke = root / "studies" / "smoke"
    assert code == 0, out
    sha = design_sha(smoke)
    for arm, seeds in (("quiet", (0, 1, 2)), ("loud", (3, 4, 5))):
        for seed in seeds:
            assert json.loads((smoke / "runs" / arm / f"seed{seed}" / "run.json").read_text())["plan_sha256"] == sha
            assert json.loads((smoke / "exports" / arm / f"seed{seed}" / "run.json").read_text())["plan_sha256"] == sha
            assert (smoke / "results" / f"seed{seed}.json").is_file()
    noise = json.loads((smoke / "runs" / "loud" / "seed3" / "config.json").read_text())["game"]["sensor_noise"]
    assert noise == 0.2
    result = json.loads((smoke / "results" / "results.json").read_text())
    assert result["plan_sha256"] == sha and [r["name"] for r in result["claims"]] == [
        "regular_fraction_loud_vs_quiet", "turn_taking_fraction_loud_vs_quiet", "turn_taking_evolves_quiet"]
    # three seeds an arm cannot reach significance in a family of 2 (n_min 5), nor a paper claim on 3 seeds
    assert all(r["verdict"] == "inconclusive (too few seeds)" for r in result["claims"]), result["claims"]
    # two looks: the first (2 seeds an arm) left every row undecided, so the second look's seeds were evolved
    first, second = (json.loads((smoke / "results" / "looks" / f"look{k}.json").read_text()) for k in (1, 2))
    assert (first["stop"], first["seeds"], second["stop"], second["seeds"]) == (False, 2, True, 3)
    assert [x["seeds"] for x in result["looks"]] == [2, 3]
    assert result["status"] == "final: the last look is reached, 3 of 3 rows undecided"
    assert sum(x["alpha"] for x in result["looks"]) == pytest.approx(0.05)
    assert (smoke / "results" / "forest.png").stat().st_size > 10_000
    assert (smoke / "results" / "table.md").read_text().count("\n") == 5
    page = (smoke / "results" / "index.html").read_text()
    assert "regular_fraction_loud_vs_quiet" in page and "data:image/png;base64," in page
    before = smoke_files(smoke)
    code, again = run_smoke(root, "-c", "2", env=env)
    assert code == 0 and "Nothing to be done" in again, again
    assert smoke_files(smoke) == before


@pytest.mark.slow
def test_the_next_look_is_built_only_while_a_row_is_undecided(smoke):
    """With look 1's decision on disk saying stop, the workflow builds no job for look 2's seeds (2 and 5); saying
    go on, it does."""
    root = smoke.parents[1]
    assert register(["studies/smoke", "--underpowered"]) == 0
    looks = smoke / "results" / "looks"
    looks.mkdir(parents=True)
    for stop, listed in ((True, False), (False, True)):
        (looks / "look1.json").write_text(json.dumps(dict(look=1, seeds=2, stop=stop)))
        code, _, out = dry_run(root)
        assert code == 0, out
        assert ("evolve_quiet_1" in out) is listed and ("seed5" in out) is listed, out


# --- the confirmatory study in the study format ------------------------------------------------------------


@pytest.mark.slow
@pytest.mark.parametrize("name", ["confirmatory", "exploratory"])
def test_the_confirmatory_and_exploratory_study_folders_decide_the_committed_bytes(name, tmp_path, monkeypatch):
    """studies/confirmatory and studies/exploratory (the registered catalog plan at one of its seed sets, with its
    addendum) decided by the one flow from the committed per-seed files: results.json, both tables and
    comparison.md are the committed bytes."""
    import dataclasses
    import shutil

    from tt_jax.study import decided, flow, seeds

    monkeypatch.chdir(ROOT)
    study = design.load(Path("studies") / name)
    committed = Path(study.results)
    out = tmp_path / name
    shutil.copytree(committed / "attractors", out / "attractors")
    for seed in study.seeds:
        shutil.copy(committed / f"seed{seed}.json", out / f"seed{seed}.json")
    study = dataclasses.replace(study, results=str(out))
    plug = design.plug(study)
    plan = flow.load_plan(study, plug)
    runs = {s: seeds.checked_run(study, plan, s) for s in study.seeds}
    measured = seeds.measure(study, plan, runs=runs, plug=plug)
    decided.write_decided(study, plan, measured=measured, plug=plug, compared=decided.compared(study),
                          histories=lambda on: {s: runs[s][1].history() for s in on})
    for file in ("results.json", "table.md", "per_seed.md") + (("comparison.md",) if study.compare else ()):
        assert (out / file).read_bytes() == (committed / file).read_bytes(), file


# --- the study's page, in a browser ---------------------------------------------------------------------------

def open_page(browser, page: Path):
    tab = browser.new_page(viewport={"width": 1200, "height": 900})
    errors = []
    tab.on("pageerror", lambda err: errors.append(str(err)))
    tab.on("console", lambda msg: msg.type == "error" and errors.append(msg.text))
    tab.goto(page.resolve().as_uri())
    tab.wait_for_load_state("load")
    return tab, errors


def shown_images(tab) -> list[int]:
    """The natural widths of the page's images: 0 for one that failed to decode."""
    return tab.evaluate("Array.from(document.images).map(i => i.complete ? i.naturalWidth : 0)")


@contextmanager
def decided_page(browser, results: Path, *, title: str, exports: int):
    """A decided study's page (RESULTS/index.html) open, checked for what every such page shows: its title, a
    table row a claim under a header, the forest plot and the arms' curves decoded, and a link to each seed's
    export; yields (tab, the decided results.json) for the caller's own checks, then no script error."""
    decided = json.loads((results / "results.json").read_text())
    tab, errors = open_page(browser, results / "index.html")
    try:
        assert tab.title() == title
        rows = tab.locator("table").first.locator("tr")
        assert rows.count() == 1 + len(decided["claims"])  # a header and a row a claim
        widths = shown_images(tab)
        assert len(widths) == 2 and min(widths) > 400, widths  # the forest plot and the arms' curves, decoded
        assert tab.locator("a", has_text="export").count() == exports
        yield tab, decided
        assert errors == []
    finally:
        tab.close()


@pytest.mark.slow
def test_the_noise_studys_page_shows_its_plan_table_plot_curves_and_seeds(browser):
    with decided_page(browser, ROOT / "studies" / "noise" / "results", title="study noise", exports=24) as (
            tab, decided):  # every seed of the three arms
        rows = tab.locator("table").first.locator("tr")
        for claim in decided["claims"]:
            assert claim["name"] in rows.all_inner_texts()[1 + decided["claims"].index(claim)]
            assert claim["verdict"] in tab.inner_text("body")
        assert tab.locator("h2", has_text="The seeds").count() == 1
        assert "tt-jax report studies/noise/exports/noise_0.05/seed32" in tab.inner_text("body")


@pytest.mark.slow
def test_the_confirmatory_studys_page_shows_every_row_its_plots_and_seeds(browser):
    with decided_page(browser, ROOT / "docs" / "results" / "confirmatory", title="study confirmatory",
                      exports=24) as (tab, decided):  # docs/runs/seed8-31
        assert len(decided["claims"]) == 24
        assert "One look, at every seed." in tab.inner_text("body")


@pytest.mark.slow
def test_the_smoke_studys_page_says_its_looks(browser, smoke_local):
    root, _, code, out = smoke_local
    assert code == 0, out
    tab, errors = open_page(browser, root / "studies" / "smoke" / "results" / "index.html")
    try:
        text = tab.inner_text("body")
        assert "Sequential: looks at 2, 3 seeds an arm" in text, text
        assert "Status: final: the last look is reached" in text, text
        assert min(shown_images(tab)) > 400 and errors == []
        assert tab.locator("a", has_text="export").count() == 6
    finally:
        tab.close()


@pytest.mark.slow  # its simulated power tables take over 5 s on the 2-core machine
def test_registration_prints_the_power_of_an_assumed_effect_and_writes_nothing_with_check_only(smoke, capsys):
    assert register(["studies/smoke", "--check-only", "--underpowered", "--studies", "200", "--assume",
                     "regular_fraction_loud_vs_quiet=2/1,turn_taking_fraction_loud_vs_quiet=0/1,"
                     "turn_taking_evolves_quiet=0.5/0.2"]) == 0
    out = capsys.readouterr().out
    rows = {line.split(" | ")[0].strip("| "): line.split(" | ") for line in out.splitlines() if line.startswith("| ")}
    big, none = rows["regular_fraction_loud_vs_quiet"], rows["turn_taking_fraction_loud_vs_quiet"]
    # a shift of 2 sd needs a handful of seeds an arm, no shift is never powered; the plan's 3 seeds an arm, below
    # n_min, can reproduce nothing, whatever the effect
    assert 4 <= int(big[3]) <= 12 and none[3] == "over 64", out
    assert float(big[4]) == float(none[4]) == 0.0, out
    assert "stops at (fraction of simulated studies) look 1:" in out and "time, on" in out, out
    assert not (smoke / "plan.sha256").exists()
    assert_refused(register, ["studies/smoke", "--check-only", "--underpowered", "--assume", "nonsense"],
                   "ROW=EFFECT/SD", capsys, smoke)


def test_the_status_of_a_study_before_its_first_run(smoke, capsys):
    assert register(["studies/smoke", "--underpowered"]) == 0
    capsys.readouterr()
    assert study_main(["studies/smoke", "--status"]) == 0
    out = capsys.readouterr().out
    assert "arm quiet: 0 of 3 seeds started (generations none); 0 exported, 0 measured" in out, out
    assert "next: look 1 (2 seeds an arm); time left for it about" in out, out


@pytest.mark.slow
def test_the_status_of_the_smoke_study_once_it_ran(smoke_local):
    root, env, code, out = smoke_local
    assert code == 0, out
    said = subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), "studies/smoke", "--status"], cwd=root,
                          capture_output=True, text=True, env={**os.environ, **env})
    assert said.returncode == 0, said.stderr
    assert "arm loud: 3 of 3 seeds started" in said.stdout and "3 exported, 3 measured" in said.stdout, said.stdout
    assert "look 1 (2 seeds an arm)" in said.stdout and "undecided rows remain" in said.stdout, said.stdout
    assert "decided: nothing left to run" in said.stdout, said.stdout


def test_a_registered_plans_table_is_printed_and_written_and_the_plan_left_alone(smoke, capsys):
    assert register(["studies/smoke", "--underpowered"]) == 0
    hashed = (smoke / "plan.sha256").read_bytes(), (smoke / "plan.json").read_bytes()
    capsys.readouterr()
    # the plan records its underpowered rows, so the table needs no flag; --check-only writes only the JSON asked for
    assert register(["studies/smoke", "--check-only", "--power-json", "power.json"]) == 0
    out = capsys.readouterr().out
    assert "registered already" in out and "| regular_fraction_loud_vs_quiet | 2 | 5, 5 |" in out, out
    table = json.loads((smoke.parents[1] / "power.json").read_text())
    assert [r["n_min_last"] for r in table["rows"]] == [5, 5, 6] and table["looks"]["looks"] == [2, 3]
    assert ((smoke / "plan.sha256").read_bytes(), (smoke / "plan.json").read_bytes()) == hashed


def test_registration_refuses_the_generators_placeholder_hypothesis(smoke, capsys):
    from tt_jax.turn_taking.study import template as study_template

    plan = json.loads((smoke / "plan.json").read_text())
    plan["claims"][0]["hypothesis"] = study_template.HYPOTHESIS_PLACEHOLDER
    (smoke / "plan.json").write_text(json.dumps(plan, indent=1) + "\n")
    assert register(["studies/smoke", "--underpowered"]) == 2
    err = capsys.readouterr().err
    assert "regular_fraction_loud_vs_quiet is still tt-jax new-study's placeholder" in err and err.count("\n") == 1, err
    assert not (smoke / "plan.sha256").exists()


def test_a_recorded_deviation_is_decided_by_both_rules_and_can_only_undecide(tmp_path, monkeypatch):
    """A study whose deviations.json corrects the rule: every row carries the registered rule's word beside the
    corrected one, and a word only the corrected rule gives is inconclusive where the deviation keeps both."""
    from tt_jax.study import design, flow

    folder = Path("studies/noise_followup")
    shutil.copytree(ROOT / folder, tmp_path / folder, ignore=shutil.ignore_patterns("exports"))
    monkeypatch.chdir(tmp_path)
    study = design.load(folder)
    plan = flow.load_plan(study, design.plug(study))
    assert plan["rule"]["no_effect_level"] == "look" and plan["registered_rule"].get("no_effect_level") is None
    assert plan["rule"]["comparison"]["interval_method"] == "moses"
    assert plan["rule"]["comparison"]["test"] == plan["registered_rule"]["comparison"]["test"]  # merged, not replaced
    # looks 1 and 2 as measured (their seeds' committed numbers): the registered rule says "no effect" at look 2,
    # its 95 % bootstrap interval inside the band; the corrected one does not, and the study goes on to look 3
    looks = design.looks(study, plan)["looks"]
    measured = {s: json.loads((folder / "results" / f"seed{s}.json").read_text())["numbers"]
                for a in study.arms for s in a.seeds[:looks[1]]}
    result = flow.analyse(study, plan, measured, plug=design.plug(study))
    row = result["claims"][0]
    assert [x["registered_words"][row["name"]] for x in result["looks"]] == ["inconclusive", "no effect"]
    assert [x["words"][row["name"]] for x in result["looks"]] == ["inconclusive", "inconclusive"]
    assert not result["stop"] and result["status"].startswith("waiting for look 3")
    assert row["interval_confidence"] == pytest.approx(1 - 2 * result["looks"][1]["alpha"])
    low, high = row["interval"]
    assert low < -row["band"] < high < row["band"]  # the look's exact interval crosses the band's lower edge
    assert -row["band"] <= row["registered_interval"][0] and row["registered_interval"][1] <= row["band"]
    # a word only the corrected rule gives is undecided where the deviation keeps the registered rule
    assert flow.kept_word("no effect", "inconclusive", keeps=True) == "inconclusive"
    assert flow.kept_word("no effect", "inconclusive", keeps=False) == "no effect"
    assert flow.kept_word("inconclusive", "no effect", keeps=True) == "inconclusive"
    assert flow.kept_word("reproduced", "reproduced", keeps=True) == "reproduced"
    (folder / "deviations.json").write_text("{\"deviations\": 3}")
    with pytest.raises(ConfigError, match="not a deviations record"):
        flow.load_plan(design.load(folder), design.plug(study))
    (folder / "deviations.json").unlink()
    assert "registered_rule" not in flow.load_plan(design.load(folder), design.plug(study))


def test_new_study_writes_the_hypotheses_given_and_register_refuses_the_ones_left_out(tmp_path, monkeypatch, capsys):
    from tt_jax.cli.new_study import main as new_study

    monkeypatch.chdir(tmp_path)
    arms = ["--generations", "30", "--arm", "low", "0-1", '{"game": {"sensor_noise": 0.05}}', "--arm", "high", "2-3",
            '{"game": {"sensor_noise": 0.2}}', "--compare", "final_best_fitness", "high", "above", "low", "0.05"]
    why = ["--hypothesis", "final_best_fitness_high_vs_low", "louder is fitter"]
    assert new_study(["studies/given", *arms, *why]) == 0
    plan = json.loads(Path("studies/given/plan.json").read_text())
    assert plan["claims"][0]["hypothesis"] == "louder is fitter"
    assert plan["rule"]["no_effect_level"] == "look" and plan["rule"]["comparison"]["interval_method"] == "moses"
    assert "Why: louder is fitter" in Path("studies/given/preregistration.md").read_text()
    assert new_study(["studies/wrong", *arms, "--hypothesis", "fitness", "why"]) == 2
    assert "--hypothesis fitness: no comparison row of that name" in capsys.readouterr().err
    assert new_study(["studies/left", *arms]) == 0
    capsys.readouterr()
    assert register(["studies/left", "--underpowered", "--assume", "final_best_fitness_high_vs_low=0.1/0.1"]) == 2
    assert "still tt-jax new-study's placeholder" in capsys.readouterr().err
    assert not Path("studies/left/plan.sha256").exists()


def written_study(name: str, seeds=("300-303", "304-307"), *extra) -> list[str]:
    """A short two-arm study written by new_study.py in the working folder (its hypothesis given)."""
    from tt_jax.cli.new_study import main as new_study

    assert new_study([f"studies/{name}", "--generations", "30", "--arm", "low", seeds[0],
                      '{"game": {"sensor_noise": 0.05}}', "--arm", "high", seeds[1], '{"game": {"sensor_noise": 0.2}}',
                      "--compare", "final_best_fitness", "high", "above", "low", "0.05", "--hypothesis",
                      "final_best_fitness_high_vs_low", "louder is fitter", *extra]) == 0
    return [f"studies/{name}", "--studies", "50"]


@pytest.mark.slow  # its simulated power tables take over 5 s on the 2-core machine
def test_registration_refuses_what_cannot_answer_each_with_its_flag(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    study = written_study("s")
    big = "final_best_fitness_high_vs_low=1.0/0.1"  # a shift of 10 sd: power 1 at 4 seeds an arm
    # no power source
    assert register(study) == 2
    assert "no power source" in capsys.readouterr().err
    # power below 0.8: a shift of a tenth of a sd
    assert register([*study, "--assume", "final_best_fitness_high_vs_low=0.01/0.1"]) == 2
    err = capsys.readouterr().err
    assert "simulated power below 0.8" in err and "--underpowered" in err, err
    assert register([*study, "--no-power", "a test of the machinery"]) == 0  # the flag registers, and is recorded
    assert json.loads(Path("studies/s/plan.json").read_text())["no_power"] == "a test of the machinery"
    # a look no row can decide: 1 seed an arm at the first look
    looked = written_study("looks", ("310-313", "314-317"), "--looks", "1,4")
    assert register([*looked, "--assume", big]) == 2
    err = capsys.readouterr().err
    assert "looks 1 (1 seeds an arm) can decide no row" in err and "--underpowered" in err, err
    # seeds another study beside it already uses
    again = written_study("again", ("300-303", "320-323"))
    assert register([*again, "--assume", big]) == 2
    err = capsys.readouterr().err
    assert "seeds already used: 300-303 by studies/s" in err and "--reuse-seeds" in err, err
    early = written_study("early", ("6-9", "330-333"))
    assert register([*early, "--assume", big]) == 2
    assert "6-7 by the exploratory study" in capsys.readouterr().err
    assert not any(Path(f"studies/{n}/plan.sha256").exists() for n in ("looks", "again", "early"))
    # each flag registers, and the plan records what it said
    assert register([*again, "--assume", big, "--reuse-seeds"]) == 0
    assert json.loads(Path("studies/again/plan.json").read_text())["reuses_seeds"] == ["300-303 by studies/s"]
    assert register([*looked, "--assume", big, "--underpowered"]) == 0
    assert json.loads(Path("studies/looks/plan.json").read_text())["undecidable_looks"] == [1]


def test_a_pilot_is_matched_by_config_or_an_explicit_map_and_its_differences_are_named(monkeypatch):
    from dataclasses import replace

    from tt_jax.study import power_table as study_power

    monkeypatch.chdir(ROOT)  # the pilot is the committed noise study, named as the workflow names it
    pilot = Path("studies/noise")
    noise = design.load(pilot)
    ours = replace(noise, folder=Path("studies/x"), name="x", generations=80,
                   arms=tuple(design.Arm(n, a.config, a.seeds) for n, a in zip(("quiet", "loud"), noise.arms)))
    mapped = study_power.pilot_arms(ours, pilot)
    assert mapped == {"quiet": noise.arms[0].name, "loud": noise.arms[1].name}  # by config
    assert study_power.pilot_arms(ours, pilot, given="quiet=noise_0.2")["quiet"] == "noise_0.2"
    with pytest.raises(ConfigError, match="'nope' is no arm of the pilot"):
        study_power.pilot_arms(ours, pilot, given="quiet=nope")
    plan = json.loads((pilot / "plan.json").read_text())
    assert study_power.pilot_differences(ours, plan, pilot_folder=pilot, arms=mapped) == [
        f"generations {noise.generations} in the pilot, 80 here"]


def test_the_status_shows_a_seed_under_way_and_imports_no_jax(smoke, capsys):
    assert register(["studies/smoke", "--underpowered"]) == 0
    capsys.readouterr()
    run = smoke / "runs" / "quiet" / "seed0"  # a run at generation 44 that has archived nothing yet
    run.mkdir(parents=True)
    (run / "metrics.jsonl").write_text("")
    (run / "progress.json").write_text('{"generation": 44, "generations": 60}')
    assert study_main(["studies/smoke", "--status"]) == 0
    out = capsys.readouterr().out
    assert "arm quiet: 1 of 3 seeds started (generations 0: 44)" in out, out
    assert "under way: seed 0 at generation 44 (archived 0;" in out, out
    # the status reads files alone: neither JAX nor scipy.stats is imported for it
    probe = ("import sys; from tt_jax import cli; code = cli.main('study', ['studies/smoke', '--status']); "
             "print('LOADED', sorted(m for m in ('jax', 'scipy.stats') if m in sys.modules)); sys.exit(code)")
    done = subprocess.run([sys.executable, "-c", probe], cwd=smoke.parents[1], capture_output=True, text=True)
    assert done.returncode == 0 and "LOADED []" in done.stdout, done.stdout + done.stderr


def test_evolve_writes_where_the_run_stands_each_generation(tmp_path):
    from conftest import tiny_config
    from tt_jax.run.evolve import evolve

    evolve(tmp_path / "run", config=tiny_config(generations=3), seed=0)
    assert json.loads((tmp_path / "run" / "progress.json").read_text()) == {"generation": 3, "generations": 3}
