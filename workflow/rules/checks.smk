# The config, checked before any job is built: the schema (workflow/schemas/config.schema.yaml, by Snakemake's
# validate), then what a schema cannot say. Every fault is one line naming the field, a nonzero exit, and nothing
# started.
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
    """config/config.yaml's studies: seeds, the files they name, each study folder loaded with its registered
    plan (and its seeds, generations, runs and exports filled in from it), and no two studies writing one folder."""
    studies = config["studies"]
    owner = {}
    for name in config["targets"]["studies"]:
        if name not in studies:
            refuse("targets.studies", f"{name!r} is no study of the config ({', '.join(studies)})")
    for name, study in studies.items():
        if "study" in study:
            if len(study) > 1:
                refuse(f"studies.{name}", f"a study that names its folder holds `study` alone, got "
                                          f"{', '.join(sorted(set(study) - {'study'}))} too: its seeds, generations, "
                                          f"runs and exports are those of {study['study']}/study.yaml")
            study.update(from_folder(name, study["study"]))
        missing = [k for k in ("config", "seeds", "generations", "runs", "exports") if k not in study]
        if missing:
            refuse(f"studies.{name}", f"missing {', '.join(missing)} (a study holds config, seeds, generations, runs "
                                      f"and exports, or `study: FOLDER` alone)")
        seeds = checked_seeds(f"studies.{name}.seeds", study["seeds"])
        if study["config"] and not os.path.exists(repo_file(study["config"])):
            refuse(f"studies.{name}.config", f"no config file {study['config']}")
        folders = [run_dir(name, s) for s in seeds] + [export_dir(name, s) for s in seeds]
        if "study" in study:
            folders.append(FOLDERS[name].results)
        for folder in folders:
            if folder in owner and owner[folder] != name:
                refuse(f"studies.{name}", f"writes {folder}, as study {owner[folder]!r} does; give each its own folder")
            owner[folder] = name


FOLDERS = {}  # {study name: its study folder (tt_jax.study.design.Study)}, for the studies that name one


def from_folder(name, folder) -> dict:
    """A study named by its folder: the folder loaded and its registered plan checked (tt_jax.study.flow.load_plan,
    as tt-jax study does), and the fields evolve and export read, from its study.yaml."""
    from tt_jax.study import flow

    try:
        study = design.load(Path(repo_file(folder)))
        if len(study.arms) != 1 or not study.flat or isinstance(study.arms[0].config, dict) and study.arms[0].config:
            raise ConfigError(f"{folder}: the repository's workflow evolves a study of one arm, of the default config "
                              f"or a config file, with layout: flat (RUNS/seed<N>); run any other with tt-jax study run")
        flow.load_plan(study, design.plug(study))  # refused here, before any job, if it is not the registered one
        FOLDERS[name] = study
    except ConfigError as err:
        refuse(f"studies.{name}.study", str(err))
    arm = study.arms[0]
    return dict(config=arm.config or "", seeds=list(arm.seeds), generations=study.generations, runs=study.runs,
                exports=study.exports, export_options=study.export_options)
