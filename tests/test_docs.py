"""The documentation stands alone: README.md and every docs/**/*.md name no issue of a tracker (a reader of the
repository has none; say what was done and where its files are), and every markdown table has the same number
of cells in each row as in its header (an unescaped `|` inside a cell, a code span's included, breaks a row
into one cell more)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
NAMES = [str(page.relative_to(ROOT)) for page in PAGES]

# "issue 19", "Issue 20", "issues 11 and 12", "issue #12", "issue 19 item 7"
ISSUE = re.compile(r"\bissues?\s*(?:#\s*)?\d+", re.IGNORECASE)
PIPE = re.compile(r"(?<!\\)\|")  # a cell boundary: a | that no backslash escapes
SEPARATOR = re.compile(r"^\s*\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?\s*$")  # |---|:---:|

# tables written by the confirmatory study's tools, which regenerate these files: fixed there, not by hand


def outside_code_blocks(text: str):
    """(line number, line) of every line outside ``` and ~~~ fenced blocks."""
    fence = None
    for number, line in enumerate(text.splitlines(), 1):
        marker = line.lstrip()[:3]
        if marker in ("```", "~~~"):
            fence = None if fence == marker else (fence or marker)
            continue
        if fence is None:
            yield number, line


def issue_numbers(text: str) -> list[str]:
    return [f"line {n}: {m.group(0)!r}" for n, line in outside_code_blocks(text) for m in ISSUE.finditer(line)]


def tables(text: str):
    """Each table as [(line number, row)], header first: a row starting with | followed by a separator row,
    then every following row that starts with |."""
    lines = list(outside_code_blocks(text))
    i = 0
    while i < len(lines):
        number, line = lines[i]
        if (line.lstrip().startswith("|") and i + 1 < len(lines) and lines[i + 1][0] == number + 1
                and SEPARATOR.match(lines[i + 1][1])):
            table = [(number, line), lines[i + 1]]
            i += 2
            while i < len(lines) and lines[i][0] == table[-1][0] + 1 and lines[i][1].lstrip().startswith("|"):
                table.append(lines[i])
                i += 1
            yield table
        else:
            i += 1


def ragged_rows(text: str) -> list[str]:
    """Rows whose count of unescaped | differs from their table's header row's."""
    bad = []
    for table in tables(text):
        header = len(PIPE.findall(table[0][1]))
        bad += [f"line {n}: {len(PIPE.findall(row))} | against the header's {header} (line {table[0][0]})"
                for n, row in table[1:] if len(PIPE.findall(row)) != header]
    return bad


def test_the_checks_catch_what_they_are_for():
    assert issue_numbers("as issue 19 item 7 says; Issue 20; issues 11 and 12; issue #12") == [
        "line 1: 'issue 19'", "line 1: 'Issue 20'", "line 1: 'issues 11'", "line 1: 'issue #12'"]
    assert issue_numbers("the issue's bound, an issue of speed\n```\nissue 3 in a code block\n```") == []
    good = "| a | b |\n|---|:-:|\n| 1 | `x \\| y` |\n| 2 | 3 |\n\n| c |\n|---|\n| 4 |"
    assert [len(t) for t in tables(good)] == [4, 3] and ragged_rows(good) == []
    bad = "text\n| a | b |\n|---|---|\n| 1 | `x | y` |\n| 2 |\n"
    assert ragged_rows(bad) == ["line 4: 4 | against the header's 3 (line 2)",
                                "line 5: 2 | against the header's 3 (line 2)"]
    assert list(tables("| not a table |\n| without a separator |")) == []
    assert ragged_rows("```\n| a | b |\n|---|---|\n| 1 |\n```") == []


@pytest.mark.parametrize("page", PAGES, ids=NAMES)
def test_no_issue_numbers(page):
    found = issue_numbers(page.read_text(encoding="utf-8"))
    assert not found, f"{page.name} names issues a reader cannot look up (say what was done, and where):\n" + \
        "\n".join(found)


@pytest.mark.parametrize("page", PAGES, ids=NAMES)
def test_table_rows_have_the_headers_cells(page):
    bad = ragged_rows(page.read_text(encoding="utf-8"))
    assert not bad, f"{page.name}: table rows with another number of cells than their header (escape | as \\|):\n" + \
        "\n".join(bad)


def test_every_script_names_itself():
    """Each shim's docstring names its own script (a copied docstring named another one)."""
    import ast

    for script in sorted((ROOT / "scripts").glob("*.py")):
        doc = ast.get_docstring(ast.parse(script.read_text())) or ""
        assert f"scripts/{script.name}" in doc, f"{script.name}: {doc!r}"


SOURCES = sorted(
    p
    for folder in ("tt_jax", "tests", "scripts", "benchmarks", "workflow", "config", "studies")
    for p in (ROOT / folder).rglob("*")
    if p.suffix in (".py", ".sh", ".smk", ".yaml", ".toml", ".md", ".js", ".html") or p.name == "Snakefile"
)


def test_no_issue_numbers_in_code_tests_or_configs():
    """An issue number means nothing to a reader of the code: say what a thing is for instead. (This file, which
    shows the pattern to the check itself, is skipped.)"""
    found = []
    for path in SOURCES + [ROOT / "pyproject.toml", ROOT / ".ci" / "run"]:
        if path == Path(__file__).resolve():
            continue
        found += [f"{path.relative_to(ROOT)} {hit}" for hit in issue_numbers(path.read_text(encoding="utf-8"))]
    assert not found, "\n".join(found)
