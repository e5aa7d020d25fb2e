# The config, checked before any job is built: the schema (workflow/schemas/config.schema.yaml, by Snakemake's
# validate), then what a schema cannot say. Every fault is one line naming the field, a nonzero exit, and nothing
# started.
import json
import os
import sys

import jsonschema
import yaml
from snakemake.utils import validate

from tt_jax.config import ConfigError
from tt_jax.study import design

SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def refuse(field, message):
    sys.exit(f"workflow: error: {field}: {message}")


try:
    validate(config, str(SCHEMA))
except Exception:  # Snakemake's error holds the whole report; the one line names the field
    worst = jsonschema.exceptions.best_match(
        jsonschema.Draft202012Validator(yaml.safe_load(SCHEMA.read_text())).iter_errors(config))
    refuse(".".join(map(str, worst.absolute_path)) or "config", worst.message)


def checked_seeds(field, spec) -> list:
    """A study's seeds ("0-7", "0,3,5", a number or a list), as a study folder's are read (tt_jax.study.design)."""
    try:
        return list(design.parse_seeds(spec, field))
    except ConfigError as err:
        sys.exit(f"workflow: error: {err}")


def check_studies():
    """config/config.yaml's studies: seeds, the files they name, each plan's seed set, and no two studies
    writing one folder."""
    studies = config["studies"]
    owner = {}
    for name in config["targets"]["studies"]:
        if name not in studies:
            refuse("targets.studies", f"{name!r} is no study of the config ({', '.join(studies)})")
    for name, study in studies.items():
        seeds = checked_seeds(f"studies.{name}.seeds", study["seeds"])
        if study["config"] and not os.path.exists(repo_file(study["config"])):
            refuse(f"studies.{name}.config", f"no config file {study['config']}")
        folders = [f"{study['runs']}/seed{s}" for s in seeds] + [f"{study['exports']}/seed{s}" for s in seeds]
        plan = study.get("plan")
        if plan:
            for key in ("file", "addendum"):
                if not os.path.exists(repo_file(plan[key])):
                    refuse(f"studies.{name}.plan.{key}", f"no such file {plan[key]}")
            registered = json.loads(Path(repo_file(plan["file"])).read_text())["seeds"][plan["set"]]
            if sorted(registered) != sorted(seeds):
                refuse(f"studies.{name}.seeds", f"the plan's {plan['set']} set is seeds {registered[0]}-"
                                                f"{registered[-1]} ({len(registered)}), the study's are "
                                                f"{len(seeds)} others: a plan decides only the seeds it registered")
            folders.append(plan["results"])
        for folder in folders:
            if folder in owner and owner[folder] != name:
                refuse(f"studies.{name}", f"writes {folder}, as study {owner[folder]!r} does; give each its own folder")
            owner[folder] = name
