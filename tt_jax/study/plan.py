"""A registered plan: a JSON file whose SHA-256 was committed beside it (`.sha256`) before any result it
decides. `registered` refuses a file whose hash differs, with one line saying how to restore or register it;
`load_addendum` adds an addendum to a plan (docs/preregistration-addendum.md). A model's study names its files
and checks its plan's claims against its own code on top of these (`tt_jax.turn_taking.analysis.confirmatory`).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from tt_jax.config import ConfigError

def sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


STUDY_FILE = "study.yaml"


def digest(path: Path) -> str:
    """The SHA-256 a plan is registered by. A self-contained plan (one that lists its own `arms`, as the
    confirmatory plan and the noise study's do) is hashed alone. A study's plan that takes its arms, seeds and
    generations from the study.yaml beside it is hashed together with that file (the bytes of both, each after
    its name), so that the design is written once and still registered whole."""
    path = Path(path)
    data = path.read_bytes()
    design = path.parent / STUDY_FILE
    try:
        own_arms = "arms" in json.loads(data.decode("utf-8"))
    except (ValueError, UnicodeDecodeError, TypeError):
        own_arms = True  # not JSON: the reader says so; the hash is the file's
    if own_arms or not design.is_file():
        return hashlib.sha256(data).hexdigest()
    return hashlib.sha256(b"plan.json\0" + data + b"\0study.yaml\0" + design.read_bytes()).hexdigest()


def registered_hash(hash_file: Path) -> str | None:
    """The hash a `.sha256` file holds, or None where it is missing or empty."""
    if not Path(hash_file).is_file():
        return None
    words = Path(hash_file).read_text().split()
    return words[0] if words else None


def registered(path: Path, what: str, default: Path) -> tuple[dict, str]:
    """The JSON at `path` and its SHA-256, after checking it is the one registered beside it (`.sha256`); `what`
    names it in the messages ("plan", "addendum"), `default` is the registered one's path."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"no {what} at {path}; pass --{what} PATH (the registered one is "
                          f"{default})")
    hash_file = path.with_suffix(".sha256")
    want = registered_hash(hash_file)
    if want is None:
        article = "an" if what[0] in "aeiou" else "a"
        raise ConfigError(f"{path} has no registered hash beside it ({hash_file}); {article} {what} is registered "
                          f"by committing its SHA-256 there before any result it decides")
    have = digest(path)
    if want != have:
        raise ConfigError(f"{path} is not the registered {what} (SHA-256 {have[:12]}..., registered {want[:12]}...); "
                          f"restore it with git, or record the change under 'Deviations from the plan' and register "
                          f"a new {what}")
    try:
        return json.loads(path.read_text(encoding="utf-8")), have
    except (ValueError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path} is not a JSON {what}: {err}") from None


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
