"""The report's single HTML file: the page template, its style and script (package data of tt_jax.report) and
the numbers as zlib-compressed JSON in base64, inline. The browser inflates them with its own
DecompressionStream, so nothing is fetched and the file works from disk, offline. Each task has its page
(`PAGES`): a perceptual crossing run's is the ring player (ring.html, ring.js)."""

from __future__ import annotations

import base64
import html
import json
import re
import time
import zlib
from importlib import resources
from pathlib import Path

from tt_jax.report import data
from tt_jax.study.common import to_jsonable


# Where player.js's games begin: the ring page takes the part before (helpers, plots, playback, page code) so that
# both pages' overviews are drawn by one code, while the turn-taking page stays player.js whole, byte for byte.
GAMES_SECTION = "\n// ---- the games "
PLOTS = "player.js:plots"  # the part of player.js before GAMES_SECTION

# Each task's page: (template, style sheets, scripts); each list is joined in order into the one file.
PAGES = {
    "turn_taking": ("report.html", ("report.css",), ("player.js",)),
    "perceptual_crossing": ("ring.html", ("report.css", "ring.css"), (PLOTS, "ring.js")),
}


def resource(name: str) -> str:
    if name == PLOTS:
        script = resource("player.js")
        assert script.count(GAMES_SECTION) == 1, f"player.js has no single {GAMES_SECTION.strip()!r} section"
        return script.partition(GAMES_SECTION)[0] + "\n"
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
    """The page of the numbers' task (a turn-taking run's numbers name none: they are as they always were)."""
    template, styles, scripts = PAGES[numbers.get("task", "turn_taking")]
    script = "".join(map(resource, scripts))
    assert "</script" not in script.lower()  # would end the inline script early
    values = dict(title=html.escape(title), style="".join(map(resource, styles)), script=script, data=pack(numbers))
    # One pass over the template only: what is put in is never scanned again.
    return re.sub(r"\{\{(\w+)\}\}", lambda m: values[m.group(1)], resource(template))


def build(run, generations, steps: int, noise_seed: int, analysis_folder: Path, title: str,
          trials=None) -> tuple[str, dict]:
    """(the page's text, what went into it: generations, panels, notes, build seconds); `trials`: a perceptual
    crossing run's trials to show (data.collect)."""
    start = time.perf_counter()
    numbers = data.collect(run, generations, steps, noise_seed, analysis_folder, trials)
    text = page(numbers, title)
    games = numbers["games"]
    return text, dict(generations=len(generations), steps=games["steps"], trials=games.get("trials"),
                      panels=len(numbers["panels"]), notes=numbers["notes"], seconds=time.perf_counter() - start)
