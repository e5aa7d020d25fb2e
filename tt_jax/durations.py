"""How long the commands take, read at run time from the measurements committed beside the code, so that the
`takes:` line of a command's --help cannot drift from its source: tt_jax/data/benchmarks/durations.json (each
command timed as a user runs it: `python benchmarks/durations.py`) and, for evolution, the evolve benchmarks
(memory_exact.json: 500 generations of one seed end to end; generation_<S>seeds.json: the games of a generation
of S seeds in one program). Where a file or an entry is missing (an installed package without the checkout, an
item not timed yet) the text says "not measured". Every duration goes through `figure`, which the docs' tests
rely on (tests/test_durations.py)."""

from __future__ import annotations

import re
from functools import cache

from tt_jax import data

# the committed measurements, shipped in the package (tt_jax/data/benchmarks, where benchmarks/*.py write them),
# so that a command run from anywhere, or from a wheel, reads them
RESULTS = "benchmarks"
NOT_MEASURED = "not measured"


@cache
def load(name: str) -> dict | None:
    """tt_jax/data/benchmarks/NAME.json, or None where it is missing or unreadable."""
    try:
        return data.read_json(f"{RESULTS}/{name}.json")
    except (OSError, ValueError):
        return None


def entry(item: str) -> dict | None:
    """durations.json's entry of an item (benchmarks/durations.py --list), or None."""
    return ((load("durations") or {}).get("items") or {}).get(item)


def seconds(item: str) -> float | None:
    found = entry(item)
    return None if found is None else found["seconds"]


def figure(s: float | None, unit: str | None = None) -> str:
    """A duration as every page writes it: two significant figures under a second, whole seconds to 90 s, whole
    minutes to 90 minutes, then hours to a tenth; `unit` ("s", "minutes", "hours") fixes the unit."""
    if s is None:
        return NOT_MEASURED
    unit = unit or ("s" if s < 90 else "minutes" if s < 90 * 60 else "hours")
    if unit == "s":
        return f"{s:.2g} s" if s < 1 else f"{s:.0f} s"
    if unit == "minutes":
        return f"{s / 60:.0f} minutes"
    return f"{s / 3600:.1f} hours"


def about(s: float | None, unit: str | None = None) -> str:
    return NOT_MEASURED if s is None else f"about {figure(s, unit)}"


def span(values, unit: str | None = None) -> str:
    """The range of some durations in `unit`, by default the shortest's: `87-485 s`."""
    low = figure(min(values), unit)
    number, _, unit = low.partition(" ")
    return f"{number}-{figure(max(values), unit or None)}"


def of(item: str) -> str:
    """`about N s` for an item of durations.json, or `not measured`."""
    return about(seconds(item))


def machine(source: str = "durations") -> str:
    """Where a result file was measured, e.g. `the 2-core AMD EPYC machine`."""
    where = (load(source) or {}).get("machine")
    return f"the {where['cores']}-core {where['cpu']} machine" if where else "the project's machine"


def takes(item: str, what: str) -> str:
    """A --help's `takes` text for an item of durations.json: its time, what it was the time of, and where."""
    return f"{of(item)} {what}; start-up included, on {machine()}"


# --- evolution: from the evolve benchmarks ----------------------------------------------------------------------

def evolve_generation() -> float | None:
    """Seconds a generation of one seed at the paper's settings, end to end (start-up and archive included)."""
    memory = load("memory_exact")
    return None if memory is None else memory["wall_s"] / memory["generations"]


def evolve_measured() -> str:
    """What memory_exact.json measured: `500 generations in 50 s`."""
    memory = load("memory_exact")
    return NOT_MEASURED if memory is None else f"{memory['generations']} generations in {figure(memory['wall_s'])}"


def evolve_run(generations: int) -> float | None:
    """One seed's run of `generations`, end to end, at memory_exact.json's rate."""
    per = evolve_generation()
    return None if per is None else per * generations


def seed_generation(seeds: int) -> float | None:
    """Seconds per seed-generation of the games of `seeds` seeds in one program (exact integrator)."""
    found = load(f"generation_{seeds}seeds")
    return None if found is None else found["results"]["exact"]["this tree"]["seconds_per_seed_generation"]


def nearest_timed(pattern: str, seeds: int) -> tuple[int, str] | None:
    """(S, the file's name without .json) of the file of tt_jax/data/benchmarks whose name matches `pattern` (a
    regex whose one group is the number of seeds in one program; a file it leaves unmatched timed one) and whose
    S is nearest to `seeds` (the smaller on a tie), or None where no file matches."""
    timed = {}
    for f in data.files(RESULTS).iterdir():
        m = re.fullmatch(pattern, f.name)
        if m:
            timed[int(m[1] or 1)] = f.name.removesuffix(".json")
    if not timed:
        return None
    size = min(timed, key=lambda s: (abs(s - seeds), s))
    return size, timed[size]


def timed_group(seeds: int) -> int | None:
    """The number of seeds in one program nearest to `seeds` whose generation was timed
    (tt_jax/data/benchmarks/generation_<S>seeds.json; the smaller on a tie), or None where none was."""
    found = nearest_timed(r"generation_(\d+)seeds\.json", seeds)
    return None if found is None else found[0]


def first_call(seeds: int) -> float | None:
    """Seconds of the first generation's call (compilation included) of `seeds` seeds in one program."""
    found = load(f"generation_{seeds}seeds")
    return None if found is None else found["results"]["exact"]["this tree"]["first_call_s"]


# --- the confirmatory measure: from the verify item's per-seed times -------------------------------------------

def measure_times() -> dict | None:
    """{seed: (seconds under the plan, seconds under the addendum)} of the verify item, or None."""
    found = entry("verify")
    if found is None:
        return None
    return {int(seed): (t["plan"], t["addendum"]) for seed, t in found["per_seed"].items()}


def measure_text(seed: int = 9) -> str | None:
    """One seed's measure as the pages and confirm.py's --help say it, or None before verify is timed: the range
    over the seeds of the verify command (the README's: every confirmatory seed measured from nothing), and `seed`'s."""
    times = measure_times()
    if not times:
        return None
    plan, addendum = zip(*times.values())
    unit = "s" if max(plan + addendum) < 600 else None  # seconds, as confirm.py prints them, up to 10 minutes
    one = f"; seed {seed}: {figure(times[seed][0], unit)} and {figure(times[seed][1], unit)}" if seed in times else ""
    return (f"{span(plan, unit)} under the plan and {span(addendum, unit)} under the addendum "
            f"(the {len(times)} seeds of the verify command{one})")
