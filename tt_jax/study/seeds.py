"""A study's seeds as its decision reads them (docs/studies.md): which seeds a decision reads (every look whose
exports exist), each seed's export checked against the registered plan, and each seed measured by the model's
plug, kept in RESULTS/seed<N>.json and reused under the same plan, so that a long measurement resumes seed by
seed. Model-free."""

from __future__ import annotations

from pathlib import Path

from tt_jax.config import ConfigError
from tt_jax.run.archive import ArchiveError, open_run
from tt_jax.run.files import read_manifest
from tt_jax.study import common, design


def measurable(study: design.Study, plan: dict) -> list[int]:
    """The seeds a decision reads: every seed of a plan without looks; of a sequential plan, the first look's
    and those of every later look whose exports all exist (the workflow exports a look only when it is needed)."""
    seq = design.looks(study, plan)
    if seq["spending"] is None:
        return study.seeds
    seeds = []
    for n in seq["looks"]:
        look = [s for a in study.arms for s in a.seeds[:n]]
        if seeds and not all(Path(study.export_dir(study.arm_of(s).name, s)).exists() for s in look):
            break
        seeds = look
    return seeds


def checked_run(study: design.Study, plan: dict, seed: int):
    """(path, run) of a seed's export, after checking it was evolved under the registered plan to the end."""
    arm = study.arm_of(seed)
    path = Path(study.export_dir(arm.name, seed))
    if not path.exists():
        raise ArchiveError(f"seed {seed} of arm {arm.name!r} has no export at {path}; evolve and export it first "
                           f"(tt-jax study run {study.folder})")
    run = open_run(path)
    manifest = read_manifest(path)
    # a catalog study's runs may predate manifests that carry the plan's hash: its registration is then the plan's
    # commit before them in git history (study.yaml's catalog.runs_record_plan: false)
    if study.runs_record_plan and manifest.get("plan_sha256") != plan["sha256"]:
        raise ConfigError(f"{path}: the run does not carry the registered plan's hash ({plan['sha256'][:12]}...; it "
                          f"records {str(manifest.get('plan_sha256'))[:12]}...): it was not evolved under the plan, "
                          f"so it cannot be decided by it")
    if int(run.generations[-1]) != study.generations - 1:
        raise ArchiveError(f"{path} ends at generation {int(run.generations[-1])}; the plan reads runs of "
                           f"{study.generations} generations (resume it)")
    return path, run


def measure(study: design.Study, plan: dict, *, runs: dict, plug, progress=None) -> dict:
    """{seed: numbers} of `runs` ({seed: (path, run)}, from `checked_run`): each seed's RESULTS/seed<N>.json where
    it was measured under this plan, else measured now by the plug and written there. `progress(items, total,
    what, unit)`: a progress bar (None: silent)."""
    bar = progress or (lambda items, total, what, unit: items)  # silent: the items as they are, no stage bar
    level = plug.needs(plan)
    out = Path(study.results)
    measured = {}
    addendum = plan.get("addendum")
    for seed, (path, run) in bar(list(runs.items()), len(runs), "seeds", "seed"):
        stages = lambda: bar(None, len(plug.LEVELS[level]), f"seed {seed}", "stage")
        measured[seed] = common.measured_file(
            out / f"seed{seed}.json", plan["sha256"], key="plan_sha256", path=path,
            measure=lambda: plug.measure(run, plan, stages()), seed=seed, under="the plan", what=plug.describe)
        if addendum is not None:  # the addendum's own measure, kept apart under the addendum's hash
            measured[seed] = dict(measured[seed], addendum=common.measured_file(
                out / plug.ADDENDUM_FOLDER / f"seed{seed}.json", addendum["sha256"], key="addendum_sha256", path=path,
                measure=lambda: plug.measure_addendum(run, plan, addendum), seed=seed, under="the addendum",
                what=plug.describe_addendum))
    return measured
