"""A registered plan: a JSON file whose SHA-256 was committed beside it (`.sha256`) before any result it
decides. The one home of a plan's file: `read` reads it, `digest` hashes it, `registration` says what is
registered and what the file is now, `write_hash` registers it, `registered` refuses a file whose hash differs,
each with one line saying what to do; `load_addendum` adds an addendum to a plan
(docs/preregistration-addendum.md). What a plan must say is checked on top of these: a study's by
`tt_jax.study.design.check_plan` (its schema and cross-references), a model's claims and labels against its own
code (its study plug)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from tt_jax.config import ConfigError
from tt_jax.run.files import write_atomic


def text_bytes(path: Path) -> bytes:
    """A file's bytes with CRLF line ends read as LF: what every hash is of, so that a checkout that writes CRLF
    (Git for Windows with core.autocrlf) holds the same registered plan as the committed LF file."""
    return Path(path).read_bytes().replace(b"\r\n", b"\n")


def sha256(path: Path) -> str:
    return hashlib.sha256(text_bytes(path)).hexdigest()


STUDY_FILE = "study.yaml"


def digest(path: Path) -> str:
    """The SHA-256 a plan is registered by. A self-contained plan (one that lists its own `arms`, as the noise
    study's does, or its own seed sets, as the confirmatory plan, a catalog, does) is hashed alone. A study's plan
    that takes its arms, seeds and generations from the study.yaml beside it is hashed together with that file
    (the bytes of both, each after its name), so that the design is written once and still registered whole.
    Each file's text is hashed with LF line ends (`text_bytes`)."""
    path = Path(path)
    data = text_bytes(path)
    design = path.parent / STUDY_FILE
    try:
        loaded = json.loads(data.decode("utf-8"))
        own_arms = "arms" in loaded or isinstance(loaded.get("seeds"), dict)
    except (ValueError, UnicodeDecodeError, TypeError):
        own_arms = True  # not JSON: the reader says so; the hash is the file's
    if own_arms or not design.is_file():
        return hashlib.sha256(data).hexdigest()
    return hashlib.sha256(b"plan.json\0" + data + b"\0study.yaml\0" + text_bytes(design)).hexdigest()


def registered_hash(hash_file: Path) -> str | None:
    """The hash a `.sha256` file holds, or None where it is missing or empty."""
    if not Path(hash_file).is_file():
        return None
    words = Path(hash_file).read_text().split()
    return words[0] if words else None


def read(path: Path, what: str = "plan", missing: str = "") -> dict:
    """The JSON object at `path`: one line where it is missing (with `missing`, what to do), not JSON, or not
    an object."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"no {what} at {path}" + (f"; {missing}" if missing else ""))
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path} is not a JSON {what}: {err}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a JSON object, the {what} (docs/studies.md)")
    return data


def registration(path: Path) -> tuple[str | None, str]:
    """(the hash registered beside the plan at `path`, None where none is; the plan's hash now)."""
    return registered_hash(Path(path).with_suffix(".sha256")), digest(path)


def write_hash(path: Path) -> str:
    """Register the plan at `path` as it is now: its hash into the `.sha256` beside it; returns the hash."""
    have = digest(path)
    write_atomic(Path(path).with_suffix(".sha256"), have + "\n")
    return have


def registered(path: Path, what: str, default: Path) -> tuple[dict, str]:
    """The JSON at `path` and its SHA-256, after checking it is the one registered beside it (`.sha256`); `what`
    names it in the messages ("plan", "addendum"), `default` is the registered one's path."""
    path = Path(path)
    data = read(path, what, f"pass --{what} PATH (the registered one is {default})")
    want, have = registration(path)
    if want is None:
        article = "an" if what[0] in "aeiou" else "a"
        raise ConfigError(f"{path} has no registered hash beside it ({path.with_suffix('.sha256')}); {article} "
                          f"{what} is registered by committing its SHA-256 there before any result it decides")
    if want != have:
        raise ConfigError(mismatch(path, what, have, want) + f"; {AFTER_A_CHANGE}")
    return data, have


# the one advice for a registered file that changed, wherever it is met (the workflow, study.py, register.py)
AFTER_A_CHANGE = ("restore it with git: a registered plan is not edited. Before any of its seeds has run, "
                  "tt-jax register --amend registers the change; after, record it as a deviation (preregistration.md's "
                  "'Deviations from the plan' and deviations.json, docs/studies.md) or register a new study with "
                  "fresh seeds")


def mismatch(path: Path, what: str, have: str, want: str) -> str:
    """The words for a plan whose hash is not the registered one; the caller adds what to do."""
    return f"{path} is not the registered {what} (SHA-256 {have[:12]}..., registered {want[:12]}...)"


def load_addendum(path: Path, plan: dict, default: Path) -> dict:
    """An addendum to `plan` (docs/preregistration-addendum.md), after checking it is the registered one, that it
    adds to this plan, and that its claim is one the plan left untested; `default`: the study's registered one."""
    addendum, have = registered(path, "addendum", default)
    if addendum.get("plan_sha256") != plan["sha256"]:
        raise ConfigError(f"{path} adds to the plan {str(addendum.get('plan_sha256'))[:12]}..., not to "
                          f"{plan['sha256'][:12]}...; pass the plan it was registered for")
    name = addendum["claim"]["name"]
    if not any(c["name"] == name and c["kind"] == "not tested" for c in plan["claims"]):
        raise ConfigError(f"{path}: the plan has no untested claim {name!r} for the addendum to measure")
    addendum["sha256"] = have
    return addendum
