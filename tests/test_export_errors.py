"""A damaged export (`tt_jax.run.export`) is refused in one line that names the file and the key and says how to
write it again, from the loader every analysis opens it with (`archive.open_run`) and on the command line:
exit code 2, one line on stderr, no traceback."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import assert_refused
from tt_jax.cli import main
from tt_jax.run.archive import ArchiveError, open_run
from tt_jax.run.export import BEST_KEYS, ELITE_KEYS, write_export

ROOT = Path(__file__).parent.parent
FIXTURE = Path(__file__).parent / "fixtures" / "archive_two_populations"  # 6 generations, 2 elites


@pytest.fixture
def exported(tmp_path):
    out = tmp_path / "export"
    write_export(open_run(FIXTURE), out, best_every=2, elites_every=4, source=str(FIXTURE))
    return out


def drop_key(file: Path, key: str) -> None:
    with np.load(file) as f:
        arrays = {k: f[k] for k in f.files if k != key}
    np.savez_compressed(file, **arrays)


def write_json(file: Path, value) -> None:
    file.write_text(json.dumps(value))


def edit_json(file: Path, drop: str) -> None:
    data = json.loads(file.read_text())
    del data[drop]
    write_json(file, data)


# (how the export is damaged, words the one line must hold): every file the loader reads, and every key
DAMAGE = (
    [(("drop", "best_pairs.npz", k), ["best_pairs.npz has no", repr(k)]) for k in BEST_KEYS]
    + [(("drop", "elites.npz", k), ["elites.npz has no", repr(k)]) for k in ELITE_KEYS]
    + [(("remove", name), [f"{name} is missing"]) for name in ("best_pairs.npz", "elites.npz", "run.json",
                                                                 "config.json", "metrics.jsonl")]
    + [(("garbage", name), [f"{name} is unreadable"]) for name in ("best_pairs.npz", "elites.npz", "export.json",
                                                                     "run.json", "config.json")]
    + [(("truncate", name), [f"{name} is unreadable"]) for name in ("best_pairs.npz", "elites.npz")]
    + [(("edit", "export.json", k), ["export.json has no", repr(k)]) for k in ("source", "best_every", "elites_every",
                                                                             "generations")]
    + [(("edit", "run.json", "seed"), ["run.json has no", "'seed'"]),
       (("list", "export.json"), ["export.json holds a list"]),
       (("list", "run.json"), ["run.json holds a list"]),
       (("config", "config.json"), ["config.json is unreadable"]),
       (("format", "export.json"), ["export.json is not a tt-jax export's"]),
       (("format", "run.json"), ["run.json holds format 'tt-jax-other' version 1"])]
)


def damage(export: Path, how) -> None:
    kind, name, *key = how
    file = export / name
    if kind == "drop":
        drop_key(file, key[0])
    elif kind == "remove":
        file.unlink()
    elif kind == "garbage":
        file.write_bytes(b"garbage\n\x00\xff")
    elif kind == "truncate":
        data = file.read_bytes()
        file.write_bytes(data[: len(data) // 2])
    elif kind == "edit":
        edit_json(file, key[0])
    elif kind == "list":
        write_json(file, [1, 2])
    elif kind == "config":
        write_json(file, {"ga": {"population": "many"}})
    elif kind == "format":
        write_json(file, {**json.loads(file.read_text()), "format": "tt-jax-other"})


def fix_hint(message: str) -> list[str]:
    """The command the message says writes the export again, as argv of scripts/export.py."""
    return message.split("tt-jax export ", 1)[1].split()


@pytest.mark.parametrize("how, words", DAMAGE, ids=["-".join(h) for h, _ in DAMAGE])
def test_a_damaged_export_is_refused_in_one_line_naming_the_file_and_the_key(exported, tmp_path, capsys, how, words):
    damage(exported, how)
    with pytest.raises(ArchiveError) as refused:
        open_run(exported)
    message = str(refused.value)
    assert "\n" not in message and message.startswith(f"{exported} is not a readable tt-jax export: ")
    for w in words:
        assert w in message, (w, message)
    # the hint names the run the export came from, where export.json still says it
    source_lost = how[1] == "export.json" and (how[0] not in ("edit", "format") or how[2:] == ("source",))
    assert fix_hint(message) == ["RUN" if source_lost else str(FIXTURE), "--out", str(exported), "--overwrite"]
    # every analysis opens it so: one line, exit code 2, nothing written over
    assert_refused(lambda argv: main("trails", argv), [str(exported), "--out", str(tmp_path / "t")], words[0],
                   capsys, exported)


def test_the_hint_writes_the_export_again(exported, capsys):
    drop_key(exported / "elites.npz", "fitness_b")
    with pytest.raises(ArchiveError) as refused:
        open_run(exported)
    assert main("export", fix_hint(str(refused.value))) == 0
    capsys.readouterr()
    export = open_run(exported)
    assert export.generations.tolist() == [0, 5]  # the default --elites-every 100 and --best-every 10: 0 and the last
    np.testing.assert_array_equal(export.fitness(5)[1], open_run(FIXTURE).fitness(5)[1])


def test_damaged_metrics_are_refused_in_one_line_when_read(exported, tmp_path, capsys):
    (exported / "metrics.jsonl").write_text('{"generation": 0, "best_fitness_a": 0.1}\nnot json\n')
    export = open_run(exported)  # opens: the metrics are read on demand
    with pytest.raises(ArchiveError, match="metrics.jsonl is unreadable .*--overwrite"):
        export.history()
    assert_refused(lambda argv: main("evolution", argv), [str(exported), "--out", str(tmp_path / "e")],
                   "metrics.jsonl is unreadable", capsys, exported)


def test_the_script_exits_2_with_one_line_for_a_missing_key(exported, tmp_path):
    drop_key(exported / "best_pairs.npz", "genomes_a")
    done = subprocess.run([sys.executable, str(ROOT / "scripts" / "trails.py"), str(exported), "--out",
                           str(tmp_path / "t")], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in done.stderr, done.stderr
    assert lines[0].startswith("tt-jax trails: error: ") and "best_pairs.npz has no 'genomes_a'" in lines[0]
    assert not (tmp_path / "t").exists()


def test_an_intact_export_and_the_committed_ones_still_open(exported):
    assert open_run(exported).generations.tolist() == [0, 2, 4, 5]
    committed = open_run(ROOT / "docs" / "runs" / "seed0")
    assert committed.seed == 0 and len(committed.history()["generation"]) == committed.info["generations"]
