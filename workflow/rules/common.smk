# Names of the files each stage makes, from the studies of config/config.yaml; nothing here runs anything (the
# jobs' shells and helpers are the package's, tt_jax/workflow/jobs.smk).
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


def export_input(name, seed) -> list:
    return starts_from_export(exported(name, seed), evolved(name, seed))


def plan_of(name) -> dict:
    return STUDIES[name]["plan"]


def measured(name, seed) -> list:
    out = plan_of(name)["results"]
    return [f"{out}/seed{seed}.json", f"{out}/attractors/seed{seed}.json"]


def decided(name) -> list:
    out = plan_of(name)["results"]
    files = [f"{out}/{f}" for f in ("results.json", "table.md", "per_seed.md", "forest.png")]
    return files + ([f"{out}/comparison.md"] if plan_of(name).get("compare") else [])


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
