"""What the package reads at run time, shipped inside it: the measured durations that every --help quotes
(benchmarks/, where benchmarks/*.py write them), the registered catalog of paper claims (confirmatory_plan.json
and its hash confirmatory_plan.sha256), the published PCE runs (pce_pub_data/). These are the one committed copy
of each file, real files and no links (a link checks out as its text where links are off), so the checkout and
the wheel read the same bytes.

Read them as resources: `files` gives a Traversable (read_text, read_bytes, iterdir, `/`), which an install that
is not plain files (a zip) serves too. `path` is for the one reader that must hand a filesystem path on."""

from __future__ import annotations

import atexit
import json
import tempfile
from contextlib import ExitStack
from functools import reduce
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

# the folders `path` copied files into (none where the package is plain files), removed when the process ends
_copies = ExitStack()
atexit.register(_copies.close)


def files(name: str = "") -> Traversable:
    """The packaged file or folder `name` ("benchmarks/durations.json"; "" for the folder itself)."""
    return reduce(lambda where, part: where / part, [p for p in name.split("/") if p], resources.files(__name__))


def read_text(name: str) -> str:
    return files(name).read_text(encoding="utf-8")


def read_json(name: str):
    """The packaged JSON file `name`, parsed: OSError where it is missing, ValueError where it is not JSON."""
    return json.loads(read_text(name))


def path(name: str) -> Path:
    """The packaged file `name` as a filesystem path, for a reader that opens paths (the catalog, read with the
    hash beside it): the file itself where the package is plain files (importlib.resources.as_file's answer),
    else a copy of it and of the files beside it of the same stem, in one folder kept until the process ends."""
    found = files(name)
    if isinstance(found, Path):
        return found
    folder = Path(_copies.enter_context(tempfile.TemporaryDirectory(prefix="tt_jax_data_")))
    parent, _, leaf = name.rpartition("/")
    stem = leaf.split(".")[0]
    for item in files(parent).iterdir():
        if item.is_file() and item.name.split(".")[0] == stem:
            (folder / item.name).write_bytes(item.read_bytes())
    return folder / leaf
