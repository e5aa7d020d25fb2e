# Names of the files each stage makes, from the studies of the config; nothing here runs anything.
import os

STUDIES = config["studies"]


def seed_list(spec) -> list:
    """ "0-7", "0,3,5" or a YAML list, checked before any rule is built (checks.smk)."""
    return checked_seeds("seeds", spec)


def seeds_of(name) -> list:
    return seed_list(STUDIES[name]["seeds"])


def groups(name) -> list:
    """The study's seeds in groups of `group_size`: one evolve job a group."""
    s, size = seeds_of(name), int(config["group_size"])
    return [s[i:i + size] for i in range(0, len(s), size)]


def repo_file(path: str) -> str:
    """A file of the repository (a config, a plan) as given where it exists from here, else under the repository."""
    return path if os.path.exists(path) else str(REPO / path)


SCRIPTS = Path(repo_file("scripts"))  # as given from the repository root, else absolute


def run_dir(name, seed) -> str:
    return f"{STUDIES[name]['runs']}/seed{seed}"


def export_dir(name, seed) -> str:
    return f"{STUDIES[name]['exports']}/seed{seed}"


def evolved(name, seed) -> str:
    """The mark an evolve job leaves when its seed's run reached the study's generations (the run folder itself is
    never an output: a failed job's outputs are deleted, and a run folder must survive to be resumed)."""
    return f"{STUDIES[name]['runs']}/.workflow/seed{seed}.evolved"


def exported(name, seed) -> str:
    return f"{export_dir(name, seed)}/export.json"


def starts_from_export(export_json, mark) -> list:
    """What an export is made from: its seed's evolve mark, unless the export exists, no evolve job of this
    workflow made it (no mark) and rerun_evolution is false: then nothing, and the export is where the study starts
    (a committed one). Stable from one call to the next, so that a finished export is not made again."""
    if os.path.exists(export_json) and not os.path.exists(mark) and not config["rerun_evolution"]:
        return []
    return [mark]


def export_input(name, seed) -> list:
    return starts_from_export(exported(name, seed), evolved(name, seed))


# an evolve job: a run folder that exists is resumed, so a failed or killed job goes on where its archive stopped
EVOLVE_SHELL = ("resume=''; if [ -e {params.first}/run.json ]; then resume=--resume; fi; "
                "python {params.script} --seeds {params.seeds} --out {params.out} --generations {params.generations} ")
# an export job: into a new folder, then swapped in, so that a failed export leaves the earlier one's files in place
# (Snakemake removes a job's declared output, export.json, before it runs; the next run exports again)
EXPORT_SHELL = ("rm -rf {params.out}.new && python {params.script} {params.run} --out {params.out}.new {params.options} "
                "> {log} 2>&1 && rm -rf {params.out}.old && (if [ -d {params.out} ]; then mv {params.out} {params.out}.old; "
                "fi) && mv {params.out}.new {params.out} && rm -rf {params.out}.old")


def plan_of(name) -> dict:
    return STUDIES[name]["plan"]


def measured(name, seed) -> list:
    out = plan_of(name)["results"]
    return [f"{out}/seed{seed}.json", f"{out}/attractors/seed{seed}.json"]


def decided(name) -> list:
    out = plan_of(name)["results"]
    files = [f"{out}/{f}" for f in ("results.json", "table.md", "per_seed.md", "forest.png")]
    return files + ([f"{out}/comparison.md"] if plan_of(name).get("compare") else [])


def resources_of(stage) -> dict:
    return dict(config["resources"][stage])


def one_of(values) -> str:
    """A wildcard constraint: exactly these values."""
    return "|".join(str(v) for v in values)


def targets() -> list:
    want = config["targets"]
    files = []
    for name in want["studies"]:
        files += [exported(name, s) for s in seeds_of(name)]
        if "plan" in STUDIES[name]:
            files += decided(name)
    for name in want["analyses"]:
        files += ANALYSIS_OUTPUTS[name]()
    return files
