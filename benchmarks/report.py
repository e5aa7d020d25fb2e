"""Size and build time of a run's HTML report (scripts/report.py), and how long a browser takes to show it.

    python benchmarks/report.py RUN [RUN ...] [--generations spread:100] [--steps 1000] [--screenshot docs/report.png]

Each run's report is built by scripts/report.py in a child process (so the time is what a user waits: start-up,
JAX's compilation, the replays and the page), into a temporary file; headless Chromium (playwright, Debian's
/usr/bin/chromium) then opens it from disk and the time until the page says it is drawn is taken. Writes
tt_jax/data/benchmarks/report.json; --screenshot saves a picture of the first run's report mid-game.
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import machine, write

ROOT = Path(__file__).resolve().parents[1]
CHROMIUM = "/usr/bin/chromium"


def build(run: Path, out: Path, generations: str, steps: int) -> dict:
    start = time.perf_counter()
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "report.py"), str(run), "--out", str(out),
                           "--generations", generations, "--steps", str(steps)], capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        sys.exit(f"report.py failed on {run}: {done.stderr.strip()}")
    line = done.stdout.strip().splitlines()[-1]
    player = int(re.search(r"(\d+) generations' games", line).group(1))
    from tt_jax.run.archive import open_run

    archived = len(open_run(run).generations)
    return dict(run=str(run), history_generations=archived, player_generations=player, steps=steps,
                generations_option=generations, bytes=out.stat().st_size, megabytes=round(out.stat().st_size / 1e6, 3),
                build_wall_s=round(wall, 2), report_py_says=line.replace(str(out), "REPORT.html"))  # no temp paths


def small_png(path: Path, budget: int = 300_000) -> None:
    """A palette PNG (the page has few colours), made narrower until it fits the budget."""
    from PIL import Image

    image = Image.open(path).convert("RGB")
    while True:
        image.quantize(colors=96, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)
        if path.stat().st_size <= budget or image.width < 700:
            return
        image = image.resize((int(image.width * 0.85), int(image.height * 0.85)), Image.LANCZOS)


def open_in_browser(path: Path, screenshot: Path | None) -> float:
    """Seconds from opening the file:// URL to the page's data-ready mark; the screenshot mid-game if asked."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM)
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        start = time.perf_counter()
        page.goto(path.resolve().as_uri())
        page.wait_for_selector("body[data-ready]", timeout=60_000)
        ready = time.perf_counter() - start
        if screenshot is not None:
            page.fill("#time", "430")  # mid-game: trails, wedges and a holder to see
            page.screenshot(path=str(screenshot), full_page=True, type="png")
            small_png(screenshot)
        browser.close()
    return round(ready, 2)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", type=Path, nargs="+")
    p.add_argument("--generations", default="spread:100", help="scripts/report.py's --generations (default its own)")
    p.add_argument("--steps", type=int, default=1000)
    p.add_argument("--screenshot", type=Path, default=None, help="PNG of the first run's report")
    args = p.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, run in enumerate(args.runs):
            out = Path(tmp) / f"report{i}.html"
            row = build(run, out, args.generations, args.steps)
            row["browser_ready_s"] = open_in_browser(out, args.screenshot if i == 0 else None)
            print(f"{run}: {row['history_generations']} generations, {row['player_generations']} in the player: "
                  f"{row['megabytes']:.2f} MB, built in {row['build_wall_s']:.1f} s, drawn by Chromium in "
                  f"{row['browser_ready_s']:.1f} s")
            rows.append(row)
    if args.screenshot is not None:
        print(f"screenshot {args.screenshot}: {args.screenshot.stat().st_size / 1e3:.0f} kB")
    write(
        "report",
        dict(
            benchmark="report",
            machine=machine(),
            command=" ".join(["python", "benchmarks/report.py"] + sys.argv[1:]),
            runs=rows,
        ),
    )


if __name__ == "__main__":
    main()
