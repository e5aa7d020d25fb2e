# What every workflow's jobs share: how a job calls tt-jax, the config's flags, the resources of a stage, and the
# evolve and export shells. Included by the package's study workflow (Snakefile beside this file) and by the
# repository's (workflow/Snakefile); nothing here runs anything.
import os
import shlex
import sys

# every job calls the command lines through the interpreter that runs the workflow: the same environment as
# `tt-jax study run`, from a checkout or from the wheel alone (no scripts/ needed). -P (Python 3.11 on) keeps the
# folder the job runs in off sys.path, so that a folder there named tt_jax (a copy of tt_jax/data, say) cannot
# stand in for the package
TT_JAX = f"{shlex.quote(sys.executable)}{' -P' if sys.version_info >= (3, 11) else ''} -m tt_jax"

# from the command line, "false" is a non-empty text, which Python reads as true
config["rerun_evolution"] = str(config.get("rerun_evolution", False)).lower() == "true"
config["run_uncommitted"] = str(config.get("run_uncommitted", False)).lower() == "true"


def resources_of(stage) -> dict:
    return dict(config["resources"][stage])


def one_of(values) -> str:
    """A wildcard constraint: exactly these values."""
    return "|".join(str(v) for v in values)


def starts_from_export(export_json, mark) -> list:
    """What an export is made from: its seed's evolve mark, unless the export exists, no evolve job of this
    workflow made it (no mark) and rerun_evolution is false: then nothing, and the export is where the study starts
    (a committed one). Stable from one call to the next, so that a finished export is not made again."""
    if os.path.exists(export_json) and not os.path.exists(mark) and not config["rerun_evolution"]:
        return []
    return [mark]


# an evolve job: a run folder that exists is resumed, so a failed or killed job goes on where its archive stopped
EVOLVE_SHELL = ("resume=''; if [ -e {params.first}/run.json ]; then resume=--resume; fi; "
                f"{TT_JAX} evolve --seeds {{params.seeds}} --out {{params.out}} --generations {{params.generations}} ")
# an export job: into a new folder, then swapped in, so that a failed export leaves the earlier one's files in place
# (Snakemake removes a job's declared output, export.json, before it runs; the next run exports again)
EXPORT_SHELL = (f"rm -rf {{params.out}}.new && {TT_JAX} export {{params.run}} --out {{params.out}}.new "
                "{params.options} > {log} 2>&1 && rm -rf {params.out}.old && (if [ -d {params.out} ]; then mv "
                "{params.out} {params.out}.old; fi) && mv {params.out}.new {params.out} && rm -rf {params.out}.old")
