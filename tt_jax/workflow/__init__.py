"""A study's workflow, shipped with the package (Snakefile, jobs.smk, study.smk, defaults.yaml, profiles/): what
`tt-jax study run` hands to Snakemake, so that a study runs from the wheel alone. The repository's workflow
(workflow/Snakefile) includes the same study and job rules."""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def folder() -> Path:
    """The workflow's folder as a filesystem path (Snakemake reads files, not resources): the package's own files,
    which a wheel installs as plain files."""
    found = resources.files(__name__)
    if not isinstance(found, Path):
        raise OSError(f"tt_jax's workflow files are inside {found}, not plain files; install tt-jax unpacked "
                      f"(pip install tt-jax) to run a study's workflow")
    return found


def profiles() -> list[str]:
    """The profiles shipped with the workflow (`--profile NAME`), e.g. slurm."""
    return sorted(p.name for p in (folder() / "profiles").iterdir() if (p / "config.yaml").is_file())


def threads(study_folder: Path | None = None) -> dict[str, int]:
    """The cores each stage's job takes ({"evolve": 2, ...}): defaults.yaml's resources, under a study.yaml's own
    `resources` where it sets them (as the workflow merges them)."""
    import yaml

    resources = yaml.safe_load((folder() / "defaults.yaml").read_text())["resources"]
    if study_folder is not None:
        own = yaml.safe_load((Path(study_folder) / "study.yaml").read_text()) or {}
        for stage, values in (own.get("resources") or {}).items():
            resources[stage] = {**resources.get(stage, {}), **values}
    return {stage: int(values["cpus_per_task"]) for stage, values in resources.items()}
