"""The studies as a workflow (workflow/Snakefile, config/config.yaml): the dry run lists the whole study, the
SLURM profile's dry run lists its jobs with their resources, the smoke study runs end to end from a config to a
decided table (and a second call finds nothing to do), and a forced analysis rule rewrites committed results
byte for byte."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # subprocesses (snakemake, and the scripts it calls)

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "--snakefile", str(ROOT / "workflow" / "Snakefile")]


def snakemake(*args, cwd=ROOT, env=None, timeout=1200):
    r = subprocess.run(SNAKEMAKE + list(args), cwd=cwd, capture_output=True, text=True, timeout=timeout,
                       env={**os.environ, **(env or {})})
    return r.returncode, r.stdout + r.stderr


def job_counts(text: str) -> dict:
    """The dry run's "Job stats" table: {rule: count}."""
    block = text.split("Job stats:", 1)[1].split("\n\n", 1)[0]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)$", block, re.M)}


def test_the_dry_run_lists_the_whole_study():
    code, out = snakemake("-n", "--forceall", "--config", "rerun_evolution=true")
    assert code == 0, out
    jobs = job_counts(out)
    # groups of 4 seeds: 6 evolve jobs for seeds 8-31, 2 for 0-7 and for each structure and PCE
    assert sum(v for k, v in jobs.items() if k.startswith("evolve_confirmatory_")) == 6
    assert {k for k in jobs if k.startswith("evolve_exploratory_")} == {"evolve_exploratory_0", "evolve_exploratory_1"}
    assert jobs["export_confirmatory"] == 24 and jobs["export_exploratory"] == 8
    assert jobs["measure_confirmatory"] == 24 and jobs["measure_exploratory"] == 8
    assert jobs["decide_confirmatory"] == jobs["decide_exploratory"] == 1
    for rule in ("export_one_population", "export_same_genome", "export_pce"):
        assert jobs[rule] == 8
    assert jobs["structures"] == jobs["ghost"] == jobs["evidence"] == jobs["reference_figures"] == 1
    assert "-m tt_jax evolve --seeds 8,9,10,11 --out checkpoints/confirmatory --generations 10000" in out
    assert "-m tt_jax study studies/confirmatory --seeds 8 --measure-only" in out
    assert "-m tt_jax study studies/confirmatory --no-progress" in out
    assert "--plan tt_jax/data/confirmatory_plan.json" in out  # the runs carry the plan's hash


def test_the_committed_exports_are_where_the_study_starts():
    """On the committed files nothing is evolved, exported or measured again unless asked."""
    code, out = snakemake("-n")
    assert code == 0, out
    assert not re.search(r"^(rule|localrule) (evolve|export|measure)_", out, re.M), out


def test_the_slurm_profiles_dry_run_lists_the_jobs_and_their_resources():
    code, out = snakemake("-n", "--forceall", "--profile", str(ROOT / "tt_jax" / "workflow" / "profiles" / "slurm"),
                          "--config", "group_size=1", "rerun_evolution=true")
    assert code == 0, out
    jobs = job_counts(out)
    assert sum(v for k, v in jobs.items() if k.startswith("evolve_confirmatory_")) == 24  # one seed a job
    block = out.split("rule evolve_confirmatory_23:", 1)[1].split("\n\n", 1)[0]
    assert "seed31.evolved" in block
    resources = next(line for line in block.splitlines() if line.strip().startswith("resources:"))
    for want in ("slurm_account=", "slurm_partition=", "runtime=120", "mem_mb=4000", "cpus_per_task=2"):
        assert want in resources, resources
    measure = out.split("rule measure_confirmatory:", 1)[1].split("\n\n", 1)[0]
    assert "runtime=60" in measure and "mem_mb=8000" in measure


def test_the_smoke_study_runs_end_to_end_and_a_second_call_does_nothing(tmp_path):
    env = dict(JAX_COMPILATION_CACHE_DIR=str(tmp_path / "xla"))  # the jobs share their compiled programs
    code, out = snakemake("--configfile", str(ROOT / "config" / "smoke.yaml"), "--directory", str(tmp_path), "-c", "2",
                          cwd=tmp_path, env=env)
    assert code == 0, out
    smoke = tmp_path / "smoke"
    for seed in (0, 1):  # every stage's output
        assert (smoke / "runs" / f"seed{seed}" / "run.json").is_file()
        assert (smoke / "exports" / f"seed{seed}" / "export.json").is_file()
        assert (smoke / "results" / f"seed{seed}.json").is_file()
        assert (smoke / "results" / "attractors" / f"seed{seed}.json").is_file()
    import json

    result = json.loads((smoke / "results" / "results.json").read_text())
    assert result["arms"] == {"default": [0, 1]} and len(result["claims"]) == 24
    assert all(r["verdict"] == "inconclusive (too few seeds)" for r in result["claims"])  # 2 seeds decide nothing
    table = (smoke / "results" / "table.md").read_text()
    assert "`three_attractors`" in table and table.count("\n") == 26
    assert (smoke / "results" / "index.html").is_file()  # the study's page, as any study's
    # the logs keep each long step's progress
    log = (tmp_path / "logs" / "measure" / "smoke_seed0.log").read_text()
    assert "seeds: 100%" in log and "6/6" in log
    code, again = snakemake("--configfile", str(ROOT / "config" / "smoke.yaml"), "--directory", str(tmp_path), "-c",
                            "2", cwd=tmp_path, env=env)
    assert code == 0 and "Nothing to be done" in again, again


def test_a_forced_decide_rewrites_the_committed_results_byte_for_byte(tmp_path):
    """decide_exploratory, forced, in a copy of the files it reads (the study folder and the catalog plan read from
    the repository, as from a folder snakemake runs elsewhere): results.json, its tables and page come back
    equal."""
    results = Path("docs/results/confirmatory/exploratory")
    for seed in range(8):
        shutil.copytree(ROOT / "docs" / "runs" / f"seed{seed}", tmp_path / "docs" / "runs" / f"seed{seed}")
    shutil.copytree(ROOT / results, tmp_path / results)
    for name in ("docs/results/confirmatory/addendum.json", "docs/results/confirmatory/addendum.sha256",
                 ):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / name, tmp_path / name)
    # the target first: --forcerun takes every value after it
    code, out = snakemake(str(results / "results.json"), "--directory", str(tmp_path), "-c", "2", "--forcerun",
                          "decide_exploratory", cwd=tmp_path)
    assert code == 0, out
    assert "rule decide_exploratory:" in out
    for name in ("results.json", "table.md", "per_seed.md", "index.html"):
        assert (tmp_path / results / name).read_bytes() == (ROOT / results / name).read_bytes(), name


def bad_config(tmp_path, change) -> Path:
    """config/config.yaml changed by `change`, written to tmp_path (passed with --configfile, which replaces the
    fields it names)."""
    import yaml

    data = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _study(data, name):
    return data["studies"][name]


BAD_CONFIGS = {
    "group_size below 1": (lambda d: d.update(group_size=0), "group_size: 0 is less than the minimum of 1"),
    "a range ending before its start": (
        lambda d: _study(d, "one_population").update(seeds="5-2"),
        "studies.one_population.seeds: 5-2 ends before it starts",
    ),
    "an empty seed list": (lambda d: _study(d, "one_population").update(seeds=[]), "studies.one_population.seeds"),
    "seeds beside a study folder": (
        lambda d: _study(d, "confirmatory").update(seeds="32-271"),
        "studies.confirmatory: a study that names its folder holds `study` alone, got seeds too",
    ),
    "a study without its runs": (
        lambda d: d["studies"].update(extra=dict(config="", seeds="40-41", generations=10, exports="x")),
        "studies.extra: missing runs",
    ),
    "a missing config file": (
        lambda d: _study(d, "same_genome").update(config="config/models/nothing.json"),
        "studies.same_genome.config: no config file config/models/nothing.json",
    ),
    "a missing study folder": (
        lambda d: _study(d, "exploratory").update(study="studies/nothing"),
        "studies.exploratory.study: no study.yaml in",
    ),
    "two studies in one folder": (
        lambda d: _study(d, "same_genome").update(runs="checkpoints/structures/one_population"),
        "as study 'one_population' does",
    ),
    "an unknown field": (lambda d: _study(d, "pce").update(generation=5), "Additional properties are not allowed"),
}


@pytest.mark.parametrize("case", sorted(BAD_CONFIGS))
def test_a_bad_config_is_one_line_before_any_job(case, tmp_path):
    change, words = BAD_CONFIGS[case]
    code, out = snakemake("--configfile", str(bad_config(tmp_path, change)), "-n", "--directory", str(tmp_path),
                          cwd=ROOT)
    errors = [line for line in out.splitlines() if "error" in line.lower()]
    assert code != 0 and len(errors) == 1 and words in errors[0], out
    assert "Job stats" not in out and not (tmp_path / "checkpoints").exists()
