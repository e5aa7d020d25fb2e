"""The report's single HTML file: the page template, its style and script (package data of tt_jax.report) and
the numbers as zlib-compressed JSON in base64, inline. The browser inflates them with its own
DecompressionStream, so nothing is fetched and the file works from disk, offline."""

from __future__ import annotations

import base64
import html
import json
import re
import time
import zlib
from importlib import resources
from pathlib import Path

from tt_jax.analysis.common import to_jsonable
from tt_jax.report import data


def resource(name: str) -> str:
    return resources.files("tt_jax.report").joinpath(name).read_text(encoding="utf-8")


def pack(numbers: dict) -> str:
    text = json.dumps(to_jsonable(numbers), separators=(",", ":"), allow_nan=False)
    return base64.b64encode(zlib.compress(text.encode(), 9)).decode("ascii")


def unpack(text: str) -> dict:
    """The numbers back from a page's data block (for tests and for reading a report from Python)."""
    return json.loads(zlib.decompress(base64.b64decode(text)))


def data_block(page_text: str) -> str:
    return re.search(r'<script id="report-data" type="application/octet-stream">([^<]*)</script>', page_text).group(1)


def page(numbers: dict, title: str) -> str:
    script = resource("player.js")
    assert "</script" not in script.lower()  # would end the inline script early
    values = dict(title=html.escape(title), style=resource("report.css"), script=script, data=pack(numbers))
    # One pass over the template only: what is put in is never scanned again.
    return re.sub(r"\{\{(\w+)\}\}", lambda m: values[m.group(1)], resource("report.html"))


def build(run, generations, steps: int, noise_seed: int, analysis_folder: Path, title: str) -> tuple[str, dict]:
    """(the page's text, what went into it: generations, panels, notes, build seconds)."""
    start = time.perf_counter()
    numbers = data.collect(run, generations, steps, noise_seed, analysis_folder)
    text = page(numbers, title)
    return text, dict(generations=len(generations), steps=steps, panels=len(numbers["panels"]), notes=numbers["notes"],
                      seconds=time.perf_counter() - start)
