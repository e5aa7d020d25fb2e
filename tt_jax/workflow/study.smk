# A study folder (docs/studies.md): `tt-jax study run studies/NAME -c 2` evolves its arms (one
# job per group of seeds of an arm, resuming run folders), exports each seed, measures each seed under the
# study's registered plan and decides every claim (results.json, tables, forest.png). The study and its plan are
# checked here, when the jobs are built: a bad study, an unregistered or changed plan, or a plan whose arms or
# seeds are not the study's stops the workflow in one line before anything runs.
import json
import re
import subprocess
import sys

from tt_jax.config import ConfigError
from tt_jax.study import design, flow, schedule

try:
    STUDY = design.load(config["study"])
    STUDY_PLAN = flow.load_plan(STUDY, design.plug(STUDY))
except ConfigError as err:
    sys.exit(f"workflow: error: {err}")


def in_history(path) -> bool:
    """Whether `path` is committed (git log knows a commit that touches it) in the repository around it."""
    try:
        done = subprocess.run(["git", "log", "-1", "--format=%H", "--", Path(path).name], capture_output=True,
                              text=True, cwd=Path(path).parent, timeout=60)
    except (OSError, subprocess.SubprocessError):
        return False
    return done.returncode == 0 and bool(done.stdout.strip())


if not config["run_uncommitted"] and not in_history(STUDY.plan.with_suffix(".sha256")):
    sys.exit(f"workflow: error: {STUDY.plan.with_suffix('.sha256')} is not in git history: commit the registration "
             f"before the first run (git add {STUDY.folder} && git commit -m 'register {STUDY.folder}'), or set "
             f"run_uncommitted: true in its study.yaml to say it is not a registered study")

PLAN_FILE = str(STUDY.plan)
MARKS = f"{STUDY.runs}/.workflow"


def rule_name(text) -> str:
    return re.sub(r"\W", "_", str(text))


def arm_config(arm) -> str:
    """The arm's config file: its own file, or the overrides written by the arm_config rule."""
    a = STUDY.arm(arm)
    if isinstance(a.config, str) and a.config:
        return a.config
    return f"{STUDY.runs}/{arm}.config.json"


def study_exported(arm, seed) -> str:
    return f"{STUDY.export_dir(arm, seed)}/export.json"


def study_export_input(arm, seed) -> list:
    return starts_from_export(study_exported(arm, seed), f"{MARKS}/seed{seed}.evolved")


DECIDED = [f"{STUDY.results}/{f}" for f in ("results.json", "table.md", "per_seed.md", "forest.png", "index.html")]
LOOKS = design.looks(STUDY, STUDY_PLAN)["looks"]  # seeds an arm at each look; one look at every seed without any


def look_seeds(k) -> list:
    """The seeds of look k (1-based): the first n_k of each arm, as the arm lists them."""
    return [s for a in STUDY.arms for s in a.seeds[:LOOKS[int(k) - 1]]]


def look_file(k) -> str:
    return f"{STUDY.results}/looks/look{k}.json"


def stopping_look() -> int:
    """The look the registered rule stops at: each look's decision (a checkpoint) read in turn, until one says
    stop. Snakemake builds a look's jobs only once the look before it is decided and did not stop: the next
    look's seeds are evolved only while a row is undecided."""
    for k in range(1, len(LOOKS) + 1):
        with open(checkpoints.study_look.get(k=k).output[0]) as f:
            if json.load(f)["stop"]:
                return k
    return len(LOOKS)


def study_targets(wildcards) -> list:
    k = stopping_look()
    return [study_exported(STUDY.arm_of(s).name, s) for s in look_seeds(k)] + DECIDED


def decide_input(wildcards) -> list:
    k = stopping_look()
    return [ancient(look_file(j)) for j in range(1, k + 1)] + \
        [ancient(f"{STUDY.results}/seed{s}.json") for s in look_seeds(k)]


STUDY_TARGETS = study_targets


for _arm in STUDY.arms:
    if not (isinstance(_arm.config, str) and _arm.config):

        rule:
            name:
                f"arm_config_{rule_name(_arm.name)}"
            output:
                f"{STUDY.runs}/{_arm.name}.config.json",
            params:
                overrides=json.dumps(_arm.config, indent=1, sort_keys=True),
            localrule: True
            # a shell, not a `run:` block, which Snakemake runs by parsing the whole workflow again (10 s)
            shell:
                "printf '%s\\n' {params.overrides:q} > {output}"

    _size = int(config["group_size"])  # study.yaml's, unless the command line (the SLURM profile: 1) sets it
    # groups of at most _size seeds, none across a look's boundary (a look evolves its own seeds), as the
    # registration's predicted time counts them
    for _g, _seeds in enumerate(schedule.groups(list(_arm.seeds), LOOKS, _size)):

        rule:
            name:
                f"evolve_{rule_name(_arm.name)}_{_g}"
            input:
                config=ancient(arm_config(_arm.name)),
                plan=ancient(PLAN_FILE),
            output:
                [f"{MARKS}/seed{s}.evolved" for s in _seeds],
            params:
                seeds=",".join(map(str, _seeds)),
                out=STUDY.arm_runs(_arm.name),
                first=STUDY.run_dir(_arm.name, _seeds[0]),
                generations=STUDY.generations,
            log:
                f"logs/{STUDY.name}/evolve_{_arm.name}_group{_g}.log",
            threads: resources_of("evolve")["cpus_per_task"]
            resources:
                **resources_of("evolve"),
            shell:
                EVOLVE_SHELL + "--config {input.config} --plan {input.plan} $resume > {log} 2>&1 && "
                "touch {output}"

    rule:
        name:
            f"export_{rule_name(_arm.name)}"
        input:
            lambda w, arm=_arm.name: study_export_input(arm, w.seed),
        output:
            f"{STUDY.export_dir(_arm.name, '{seed}')}/export.json",
        wildcard_constraints:
            seed=one_of(_arm.seeds),
        params:
            run=lambda w, arm=_arm.name: STUDY.run_dir(arm, w.seed),
            out=lambda w, arm=_arm.name: STUDY.export_dir(arm, w.seed),
            options=STUDY.export_options,
        log:
            f"logs/{STUDY.name}/export_{_arm.name}_seed{{seed}}.log",
        resources:
            **resources_of("export"),
        shell:
            EXPORT_SHELL


rule study_measure:
    input:
        export=lambda w: ancient(study_exported(STUDY.arm_of(int(w.seed)).name, w.seed)),
        plan=ancient(PLAN_FILE),
    output:
        f"{STUDY.results}/seed{{seed,{one_of(STUDY.seeds)}}}.json",
    params:
        study=str(STUDY.folder),
    log:
        f"logs/{STUDY.name}/measure_seed{{seed}}.log",
    threads: resources_of("measure")["cpus_per_task"]
    resources:
        **resources_of("measure"),
    shell:
        f"{TT_JAX} study {{params.study}} --seeds {{wildcards.seed}} --measure-only > {{log}} 2>&1"


checkpoint study_look:
    input:
        measured=lambda w: [ancient(f"{STUDY.results}/seed{s}.json") for s in look_seeds(w.k)],
        plan=ancient(PLAN_FILE),
    output:
        f"{STUDY.results}/looks/look{{k,[0-9]+}}.json",
    params:
        study=str(STUDY.folder),
    log:
        f"logs/{STUDY.name}/look{{k}}.log",
    resources:
        **resources_of("decide"),
    shell:
        f"{TT_JAX} study {{params.study}} --look {{wildcards.k}} --no-progress > {{log}} 2>&1"


rule study_decide:
    input:
        decide_input,
        plan=ancient(PLAN_FILE),
    output:
        DECIDED,
    params:
        study=str(STUDY.folder),
    log:
        f"logs/{STUDY.name}/decide.log",
    resources:
        **resources_of("decide"),
    shell:
        f"{TT_JAX} study {{params.study}} --no-progress > {{log}} 2>&1"
