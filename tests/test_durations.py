"""Every duration that README.md, docs/workflow.md, config/config.yaml and each command's --help quote is rendered
from its measurement (tt_jax/data/benchmarks/durations.json, written by benchmarks/durations.py, and the evolve
benchmarks), by the one renderer `tt_jax.durations.figure`: each page's figures are computed here from their
sources and must appear as written, and any other duration on a page fails with the page and its text, so that
two pages cannot quote two times for one command. A figure whose source is not measured yet (the verify command,
the suite) is a placeholder on the page until it is."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import pytest
import yaml

from test_readme import figures as readme_figures
from tt_jax import cli
from tt_jax import durations
from tt_jax.cli.args import Parser
from tt_jax.study.design import parse_seeds

ROOT = Path(__file__).resolve().parents[1]

# a number (or a range of two) followed by a unit of time
DURATION = re.compile(r"(?<![\w.])\d[\d,.]*(?:\s*-\s*\d[\d,.]*)?\s*(?:ms|s|seconds?|min|minutes?|h|hours?)\b")


def stray(text: str, figures: list[str]) -> list[str]:
    """The durations of `text` that are none of `figures` (its whitespace read as single spaces)."""
    text = " ".join(text.split())
    for figure in sorted(figures, key=len, reverse=True):
        text = text.replace(figure, " ")
    return DURATION.findall(text)


def placeholder(name: str, seconds: float | None, render=durations.about) -> str:
    """A figure whose source is not measured yet: the page holds NAME until it is, then the rendered figure."""
    return name if seconds is None else render(seconds)


def config() -> dict:
    """config/config.yaml, each study that names a study folder with its seeds, generations and plan from there
    (`plan`: whether it has one, as the workflow measures and decides such a study)."""
    from tt_jax.study import design

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    for study in cfg["studies"].values():
        if "study" in study:
            folder = design.load(ROOT / study["study"], configs=False)
            study.update(seeds=list(folder.seeds), generations=folder.generations, plan=str(folder.plan))
    return cfg


def seeds(study: dict) -> int:
    return len(parse_seeds(study["seeds"], "seeds"))


def group_seconds(cfg: dict) -> float:
    """The games of one evolve job: group_size seeds x the generations of a study, at generation_<S>seeds.json's
    rate per seed-generation."""
    size = cfg["group_size"]
    return durations.seed_generation(size) * size * cfg["studies"]["exploratory"]["generations"]


def measure_seconds() -> float | None:
    """A seed's measure, plan and addendum, on average over the verify command's seeds."""
    times = durations.measure_times()
    return None if not times else sum(p + a for p, a in times.values()) / len(times)


def workflow_figures() -> list[str]:
    """docs/workflow.md's table of stage times and the whole study's, and the SLURM sentence."""
    cfg = config()
    studies, size = cfg["studies"], cfg["group_size"]
    group = group_seconds(cfg)
    turn_taking = [s for name, s in studies.items() if name != "pce"]
    groups = sum(math.ceil(seeds(s) / size) for s in turn_taking)
    pce, pce_run = studies["pce"], durations.load("pce_evolution")
    assert pce_run["seeds"] == 1  # its rate is one seed's: the whole study's figure is seeds x generations x rate
    pce_seconds = seeds(pce) * pce["generations"] * pce_run["median_s_per_generation"]
    planned = sum(seeds(s) for s in studies.values() if "plan" in s)
    evidence_seeds = sum(seeds(studies[n]) for n in cfg["analyses"]["evidence"]["studies"])
    analyses = (evidence_seeds * durations.seconds("evidence_one_seed")
                + sum(durations.seconds(n) for n in ("structures", "ghost", "reference_figures")))
    decisions = sum("plan" in s for s in studies.values()) * durations.seconds("decide")
    measure = measure_seconds()
    total = None if measure is None else groups * group + pce_seconds + planned * measure + analyses + decisions
    return [
        f"{durations.about(group)} a group (the games alone: {durations.figure(durations.seed_generation(size))} "
        f"per seed-generation, `generation_{size}seeds.json`)",
        f"{sum(map(seeds, turn_taking))} seeds of turn-taking in {groups} groups: {durations.about(groups * group)}",
        f"PCE, {seeds(pce)} seeds of {pce['generations']:,} generations "
        f"({durations.figure(pce_run['median_s_per_generation'])} per seed-generation, one seed under a load average "
        f"of {pce_run['load_average']['before'][0]:.1f}, `pce_evolution.json`): {durations.about(pce_seconds)}",
        f"| export | {durations.of('export')} for a 300-generation run |",
        f"| {durations.measure_text() or 'MEASURE_SEED'} | {planned} seeds: "
        f"{placeholder('MEASURE_STUDY', None if measure is None else planned * measure)} |",
        f"| {durations.of('decide')} (the exploratory set, every seed measured) |",
        ", ".join(durations.of(n) for n in ("evidence", "structures", "ghost", "reference_figures")),
        f"{durations.about(analyses)}, evidence measured from nothing ({durations.of('evidence_one_seed')} a seed)",
        f"the column's sum without the exports: {placeholder('TOTAL_HOURS', total)}.",
        f"in the time of one ({durations.about(durations.evolve_run(studies['confirmatory']['generations']))})",
    ]


def config_figures() -> list[str]:
    """config/config.yaml's comments on group_size and on the resources."""
    cfg = config()
    size = cfg["group_size"]
    return [
        f"(the games: {durations.figure(durations.seed_generation(size))} against "
        f"{durations.figure(durations.seed_generation(1))} per seed-generation, "
        f"tt_jax/data/benchmarks/generation_{size}seeds.json and generation_1seeds.json)",
        f"{size} seeds x {cfg['studies']['exploratory']['generations']:,} generations: "
        f"{durations.about(group_seconds(cfg))} here (the games alone)",
        f"a seed: {durations.measure_text() or 'MEASURE_SEED'}",
    ]


def limits() -> list[str]:
    """Durations a page states as a limit, not a measurement: the slow marker's (its source is pyproject.toml)."""
    markers = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["pytest"]["ini_options"]["markers"]
    slow = next(m for m in markers if m.startswith("slow:"))
    return ["those " + re.search(r"over about \d+ s", slow).group()]


def yaml_text(text: str) -> str:
    """A YAML file's text with its comment marks dropped, so that a comment wrapped over lines reads as one."""
    return text.replace("#", " ")


PAGES = {
    "README.md": (lambda: readme_figures() + limits(), str),
    "docs/workflow.md": (workflow_figures, str),
    "config/config.yaml": (config_figures, yaml_text),
}


@pytest.mark.parametrize("page", sorted(PAGES))
def test_every_figure_is_its_source(page):
    figures, read = PAGES[page]
    text = " ".join(read((ROOT / page).read_text()).split())
    missing = [f for f in figures() if f not in text]
    assert not missing, f"{page}: figures that differ from their source (or were reworded):\n" + "\n".join(missing)


@pytest.mark.parametrize("page", sorted(PAGES))
def test_no_duration_on_a_page_goes_unrendered(page):
    figures, read = PAGES[page]
    found = stray(read((ROOT / page).read_text()), figures())
    assert not found, f"{page}: durations that no source renders: {found}"


PLACEHOLDERS = {"VERIFY_MINUTES": "verify", "SUITE_MINUTES": "suite", "MEASURE_SEED": "verify",
                "MEASURE_STUDY": "verify", "TOTAL_HOURS": "verify"}


def test_a_placeholder_stays_only_until_its_source_is_measured():
    for page in PAGES:
        text = (ROOT / page).read_text()
        left = [name for name, item in PLACEHOLDERS.items() if name in text and durations.entry(item) is not None]
        assert not left, f"{page}: {left} are measured now (tt_jax/data/benchmarks/durations.json): write the figures"


@pytest.mark.parametrize("name", cli.COMMANDS)
def test_every_duration_of_a_help_is_rendered(name, capsys, monkeypatch):
    # every figure the parser renders becomes FIGURE: whatever duration is left was written by hand
    monkeypatch.setattr(durations, "figure", lambda seconds, unit=None: "FIGURE")
    with pytest.raises(SystemExit):
        cli.main(name, ["--help"])
    takes = capsys.readouterr().out.split("\ntakes: ", 1)[1]
    assert "FIGURE" in takes, f"{name}.py --help quotes no measured duration: {takes}"
    assert not stray(takes, []), f"{name}.py --help: durations that no source renders: {stray(takes, [])}"


def test_the_checks_catch_what_they_are_for(monkeypatch, capsys):
    assert stray("about 5 s, 3 minutes, 2 h; 87-485 s\nand 5 min 37 s", ["about 5 s"]) == [
        "3 minutes", "2 h", "87-485 s", "5 min", "37 s"]
    assert stray("24 seeds of 10,000 generations, 500 steps, a 2-core machine, 5 hidden, AVX2", []) == []
    assert stray("about 17\n  minutes", ["about 17 minutes"]) == []  # a figure wrapped over two lines is the figure
    # a hand-written duration in a --help survives the sentinel
    monkeypatch.setattr(durations, "figure", lambda seconds, unit=None: "FIGURE")
    with pytest.raises(SystemExit):
        Parser(prog="x.py", writes="OUT/x.json", takes=f"{durations.of('trails')} a run, 10 s for two").parse_args(
            ["--help"])
    assert stray(capsys.readouterr().out.split("takes: ")[1], []) == ["10 s"]
    # the renderer's units, and a figure not measured yet
    monkeypatch.undo()
    assert [durations.figure(s) for s in (0.0338, 50.2, 1004.7, 16224)] == ["0.034 s", "50 s", "17 minutes",
                                                                            "4.5 hours"]
    assert durations.span([87, 485]) == "87-485 s" and durations.about(None) == durations.NOT_MEASURED


def test_a_studys_predicted_evolve_time_is_for_its_own_group_size(monkeypatch):
    """register.py times a seed as evolved in groups of the study's group_size, by the nearest group size timed
    (generation_<S>seeds.json: 1, 4 and 64 seeds); study.yaml's group_size is what changes it."""
    from dataclasses import replace

    from tt_jax.study import design, flow, schedule

    assert [durations.timed_group(n) for n in (1, 2, 3, 4, 8, 40, 100)] == [1, 1, 4, 4, 4, 64, 64]
    monkeypatch.chdir(Path(__file__).resolve().parents[1])  # the study names its folder as the workflow sees it
    study = design.load(Path("studies/noise_followup"))
    plan = flow.load_plan(study, design.plug(study))
    one, four = (schedule.seed_times(plan, replace(study, group_size=g)) for g in (1, 4))
    assert (one["timed_as"], four["timed_as"]) == (1, 4) and four["group"] == 4
    per_generation = lambda s: durations.seed_generation(s) * study.generations + durations.first_call(s) / s
    assert one["evolve"] == pytest.approx(per_generation(1)) and four["evolve"] == pytest.approx(per_generation(4))
    assert one["evolve"] != four["evolve"]
