"""The same bytes on every checkout: tt_jax/data holds real files (no links, which Git for Windows checks out as
their text) read as resources, from plain files or from a zip; every committed hash matches its file."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tt_jax import data
from tt_jax.study import plan as registry

from conftest import ROOT

PACKAGE_DATA = ROOT / "tt_jax" / "data"


def tracked(*patterns: str) -> list[str]:
    """`git ls-files -s` rows (mode, hash, stage and path) of the checkout's tracked files matching `patterns`."""
    return subprocess.run(["git", "ls-files", "-s", "--", *patterns], cwd=ROOT, capture_output=True, text=True,
                          check=True).stdout.splitlines()


def test_the_package_data_holds_no_link():
    links = [str(Path(where, name)) for where, folders, files in os.walk(ROOT / "tt_jax")
             for name in folders + files if Path(where, name).is_symlink()]
    assert not links, f"links in tt_jax/ (a checkout without links holds their text): {links}"
    committed = [row for row in tracked("tt_jax") if row.startswith("120000")]  # git's mode of a link
    assert not committed, committed


def test_the_package_data_reads_as_resources():
    assert data.read_json("benchmarks/durations.json")["items"]
    runs = [f.name for f in data.files("pce_pub_data").iterdir() if f.name.endswith(".json")]
    assert len(runs) == 3, runs
    catalog = data.path("confirmatory_plan.json")
    assert catalog.is_file() and catalog.with_suffix(".sha256").is_file()
    assert catalog.read_bytes() == data.files("confirmatory_plan.json").read_bytes()


@pytest.mark.slow
def test_the_package_data_serves_a_zipped_install(tmp_path):
    """tt_jax and its data imported from a zip: the resources read, and `path` gives a file with its hash
    beside it, as the catalog's reader needs."""
    archive = tmp_path / "tt_jax.zip"
    with zipfile.ZipFile(archive, "w") as z:
        z.write(ROOT / "tt_jax" / "__init__.py", "tt_jax/__init__.py")
        for f in sorted(PACKAGE_DATA.rglob("*")):
            if f.is_file() and "__pycache__" not in f.parts:
                z.write(f, str(f.relative_to(ROOT)))
    code = ("import hashlib, json, sys; from tt_jax import data; "
            "assert data.files().__class__.__name__ != 'PosixPath', data.files(); "
            "p = data.path('confirmatory_plan.json'); "
            "print(json.dumps([data.__file__, len(data.read_json('benchmarks/durations.json')['items']), "
            "hashlib.sha256(p.read_bytes()).hexdigest(), p.with_suffix('.sha256').read_text().split()[0]]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(archive)})
    assert done.returncode == 0, done.stderr
    where, items, have, want = json.loads(done.stdout)
    assert where.startswith(str(archive)) and items > 0 and have == want


def committed_hashes() -> list[Path]:
    return [ROOT / row.split("\t")[1] for row in tracked("*.sha256")]


@pytest.mark.parametrize("hash_file", committed_hashes(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_committed_hash_matches_its_file(hash_file):
    want, have = registry.registration(hash_file.with_suffix(".json"))
    assert want is not None and want == have, hash_file
