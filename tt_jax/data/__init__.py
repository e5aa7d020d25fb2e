"""What the package reads at run time, shipped inside it (read with importlib.resources): the measured durations
that every --help quotes (benchmarks -> benchmarks/results), the registered catalog of paper claims
(confirmatory_plan.json and its hash -> docs/results/confirmatory), the published PCE runs (pce_pub_data ->
tests/fixtures/pce_pub_data). Each is a link to the one committed file, so the checkout and the wheel read the
same bytes and nothing is kept twice."""

from importlib import resources
from pathlib import Path


def path(name: str) -> Path:
    """The packaged file or folder `name` as a path (the package is installed as files, never zipped)."""
    return Path(str(resources.files(__name__) / name))
