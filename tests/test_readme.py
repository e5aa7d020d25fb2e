"""README.md's figures are read from the committed JSONs (and the model's numbers from its config): each figure the
page quotes is computed here from its source and must appear as written, and any other number in its prose
must be one of a short list of citations and names, so a figure cannot drift from the file it came from."""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

from tt_jax import durations
from tt_jax.cli import args
from tt_jax.turn_taking.config import Config
from tt_jax.turn_taking.model import network

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def load(path: str) -> dict:
    return json.loads((ROOT / path).read_text())


def prose(text: str) -> str:
    """The page outside fenced code blocks, tables and inline code, with every run of whitespace one space."""
    out, fence = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fence = not fence
            continue
        if not fence and not line.lstrip().startswith("|"):
            out.append(line)
    return re.sub(r"\s+", " ", re.sub(r"`[^`]*`", " ", " ".join(out)))


def figures() -> list[str]:
    """Every figure of the page, as the page writes it, from its source."""
    results = load("docs/results/confirmatory/results.json")
    plan = load("tt_jax/data/confirmatory_plan.json")
    row = {c["name"]: c for c in results["claims"]}
    words = Counter(c["verdict"] for c in results["claims"])
    of = lambda name: f"{row[name]['k']} of {row[name]['n']}"
    existence = row["three_attractors"]["existence"]
    memory = load("tt_jax/data/benchmarks/memory_exact.json")
    c, seeds = Config(), plan["seeds"]
    return [
        # the model, from its config
        f"{network.N_INPUT} inputs, {c.network.hidden} hidden, {c.network.context} context, "
        f"{network.N_OUTPUT} outputs: {network.N_MOTOR} motor forces and {network.N_PREDICT} predictions",
        f"populations of {c.ga.population}", f"({c.ga.elites} elites)", f"all {c.ga.population ** 2} pairings",
        "games of " + ", ".join(map(str, c.game.episode_lengths[:-1])) + f" and {c.game.episode_lengths[-1]} steps",
        f"the paper's settings, {c.ga.generations:,} generations",
        f"exit code 2; a full disk is one line with the resume command and exit code {args.DISK_FULL}",
        f"named file or folder (no permission, no such folder) is one line naming it and exit code {args.FILE_ERROR}",
        f"prints the resume command and exits with code {args.INTERRUPTED}",
        # the main job, from its benchmarks
        f"2-core machine ({memory['machine']['cpu'].split(' Processor')[0]}, load average "
        f"{memory['machine']['load_average_1min']:.1f} before it) {memory['generations']} generations of the main "
        f"job took {memory['wall_s']:.1f} s end to end", f"peak memory of {memory['peak_rss_mb']:.0f} MB",
        f"the {c.ga.generations:,} generations take {durations.about(durations.evolve_run(c.ga.generations))}",
        # the verify command and the suite, from tt_jax/data/benchmarks/durations.json once timed (until then the page
        # holds the placeholder: python benchmarks/durations.py --only verify,suite)
        f"the verify command, every seed measured from nothing, takes {long_command('verify', 'VERIFY_MINUTES')}, "
        f"and the whole test suite {long_command('suite', 'SUITE_MINUTES')}",
        # the README's own test command as a new user runs it (a fresh clone and venv, the install included)
        f"took {long_command('suite_venv', 'SUITE_VENV_MINUTES')} under a load average of "
        f"{venv_load()} ({venv_summary()})",
        # the confirmatory study, from its results and its plan
        f"{len(seeds['confirmatory'])} fresh seeds of the default config were evolved for "
        f"{seeds['generations']:,} generations each",
        f"(seeds {seeds['confirmatory'][0]} to {seeds['confirmatory'][-1]})",
        f"Of the {len(results['claims'])} rows",
        f"**reproduced** ({words['reproduced']})", f"**contradicted** ({words['contradicted']})",
        f"**no effect** ({words['no effect']}), **inconclusive** ({words['inconclusive']}) and "
        f"**inconclusive (too few seeds)** ({words['inconclusive (too few seeds)']})",
        f"in both populations ({of('turn_taking_evolves')} seeds)", f"that partner ({of('live_partner_copes')})",
        f"original pairs ({of('new_couplings_worse')})", f"as a pair ({of('new_couplings_worse_than_unselected')})",
        f"collaborate better ({of('closer_genomes_collaborate')})",
        f"evolution's noise ({of('chaotic_more_adaptable_noisy')}, by a small margin)",
        f"(late on {of('turn_taking_established_late')} seeds)",
        f"holds on {of('both_predict_late')} seeds", f"({of('three_attractors')} seeds;",
        f"none of the {existence['pairs']['pairs']:,} pairs measured has the three, "
        f"{existence['pairs']['multistable']} pairs on {existence['seeds']['multistable']} seeds have two",
        f"exploratory seeds {seeds['exploratory'][0]}-{seeds['exploratory'][-1]} showed",
        f"holds seeds {seeds['confirmatory'][0]}-{seeds['confirmatory'][-1]} and",
        f"seeds {seeds['exploratory'][0]}-{seeds['exploratory'][-1]} (the plan's sets)",
    ]


def venv_load() -> str:
    found = durations.entry("suite_venv")
    return "LOAD" if found is None else f"{found['load_average_1min']:.1f}"


def venv_summary() -> str:
    """pytest's counts of that run, as its last line gave them ("642 passed, 2 skipped")."""
    found = durations.entry("suite_venv")
    return "SUMMARY" if found is None else found["summary"].split(" in ")[0]


def long_command(item: str, placeholder: str) -> str:
    """`about N minutes` from durations.json's entry of a long item, or its placeholder while it has none."""
    measured = durations.seconds(item)
    return placeholder if measured is None else durations.about(measured, "minutes")


# numbers in the prose that are no measurement: the citation, the section names, the machine
NAMES = ["Iizuka, H. & Ikegami, T. (2004)", "10(4), 361–378", "section 4", "section 4.1", "2-core",
         "on 2 cores", "about 5 s", "AVX2", "x86-64"]


def test_every_figure_is_its_source():
    text = prose(README.read_text())
    missing = [f for f in figures() if f not in text]
    assert not missing, "README figures that differ from their JSON (or were reworded):\n" + "\n".join(missing)


def test_no_number_in_the_prose_goes_unchecked():
    text = prose(README.read_text())
    for quoted in sorted(figures() + NAMES, key=len, reverse=True):
        text = text.replace(quoted, " ")
    stray = re.findall(r"[^\s]*\d[^\s]*", text)
    assert not stray, f"numbers in README.md's prose that no source checks: {stray}"


def test_the_checks_catch_what_they_are_for():
    assert prose("a `1.5 s` b\n```\n2 s\n```\n| 3 |\nc  4 `x\ny 5`") == "a b c 4 "
