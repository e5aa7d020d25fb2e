# Names of the files each stage makes, from the studies of config/config.yaml; nothing here runs anything (the
# jobs' shells and helpers are the package's, tt_jax/workflow/jobs.smk).
import os

from tt_jax.study import design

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


def layout(name):
    """Where a study's runs and exports go: its study folder's layout (tt_jax.study.design.Study, the one place
    it is written), or, for a study without one, the same flat layout of RUNS/seed<N> and EXPORTS/seed<N>."""
    if name in FOLDERS:
        return FOLDERS[name]
    s = STUDIES[name]
    return design.Study(folder=Path(name), name=name, generations=s["generations"], group_size=1, runs=s["runs"],
                        exports=s["exports"], results="", export_options="", arms=(), flat=True)


def run_dir(name, seed) -> str:
    return layout(name).run_dir("", seed)


def export_dir(name, seed) -> str:
    return layout(name).export_dir("", seed)


def study_folder(name) -> str:
    """A study folder as a job's command names it: as config.yaml gives it where it exists from here, else the
    repository's (snakemake --directory elsewhere)."""
    return repo_file(STUDIES[name]["study"])


def evolved(name, seed) -> str:
    """The mark an evolve job leaves when its seed's run reached the study's generations (the run folder itself is
    never an output: a failed job's outputs are deleted, and a run folder must survive to be resumed)."""
    return f"{STUDIES[name]['runs']}/.workflow/seed{seed}.evolved"


def exported(name, seed) -> str:
    return f"{export_dir(name, seed)}/export.json"


def export_input(name, seed) -> list:
    return starts_from_export(exported(name, seed), evolved(name, seed))


def measured(name, seed) -> list:
    """A seed's measured files under its study's plan (RESULTS/seed<N>.json) and under its addendum (the plug's
    folder: RESULTS/attractors/seed<N>.json for the turn-taking model)."""
    study = FOLDERS[name]
    files = [f"{study.results}/seed{seed}.json"]
    if study.addendum is not None:
        files.append(f"{study.results}/{design.plug(study).ADDENDUM_FOLDER}/seed{seed}.json")
    return files


def decided(name) -> list:
    study = FOLDERS[name]
    files = ["results.json", "table.md", "per_seed.md", "forest.png", "index.html"]
    return [f"{study.results}/{f}" for f in files + (["comparison.md"] if study.compare else [])]


def targets() -> list:
    want = config["targets"]
    files = []
    for name in want["studies"]:
        files += [exported(name, s) for s in seeds_of(name)]
        if name in FOLDERS:
            files += decided(name)
    for name in want["analyses"]:
        files += ANALYSIS_OUTPUTS[name]()
    return files
