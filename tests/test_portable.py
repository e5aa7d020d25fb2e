"""The same bytes on every checkout: tt_jax/data holds real files (no links, which Git for Windows checks out as
their text) read as resources, from plain files or from a zip; every committed hash matches its file; and a
checkout that writes CRLF line ends still holds the registered plans (tt_jax.study.plan hashes LF text)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from tt_jax import data
from tt_jax.config import ConfigError
from tt_jax.study import plan as registry
from tt_jax.turn_taking.study import confirmatory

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


def crlf_copy(files: list[Path], folder: Path) -> Path:
    """`files` copied into `folder` with CRLF line ends (a .sha256 as it is: it is read as words); the first."""
    folder.mkdir()
    for f in files:
        text = f.read_bytes()
        (folder / f.name).write_bytes(text if f.suffix == ".sha256" else text.replace(b"\n", b"\r\n"))
        assert f.suffix == ".sha256" or (folder / f.name).read_bytes() != text, f
    return folder / files[0].name


@pytest.mark.parametrize("files", [
    ["studies/noise_followup/plan.json", "studies/noise_followup/study.yaml", "studies/noise_followup/plan.sha256"],
    ["tt_jax/data/confirmatory_plan.json", "tt_jax/data/confirmatory_plan.sha256"],
], ids=["study", "catalog"])
def test_a_crlf_copy_of_a_registered_plan_is_still_the_registered_plan(tmp_path, files):
    """A study's plan with its study.yaml (hashed together) and a self-contained plan, as a CRLF checkout
    writes them: the check the commands run accepts them, under the committed hash."""
    copy = crlf_copy([ROOT / f for f in files], tmp_path / "plan")
    plan, have = registry.registered(copy, "plan", copy)
    assert have == (ROOT / files[-1]).read_text().split()[0] and plan["claims"]
    if copy.name == "confirmatory_plan.json":  # the catalog's own reader, its claims checked against the code
        assert confirmatory.load_plan(copy)["sha256"] == have
    changed = copy.read_bytes().replace(b"\r\n", b" \r\n", 1)  # a real change still counts
    copy.write_bytes(changed)
    with pytest.raises(ConfigError, match="is not the registered plan"):
        registry.registered(copy, "plan", copy)


def test_a_crlf_plan_hashes_as_its_lf_twin(tmp_path):
    (tmp_path / "lf").mkdir()
    lf = tmp_path / "lf" / "plan.json"
    lf.write_bytes(b'{"arms": {}, "x": "a\\r\\nb"}\n')  # an escaped \r\n inside a string is text, kept
    crlf = crlf_copy([lf], tmp_path / "crlf")
    assert registry.digest(crlf) == registry.digest(lf)
    shutil.copy(lf, tmp_path / "lf" / "other.json")
    assert registry.sha256(crlf) == registry.sha256(tmp_path / "lf" / "other.json")
