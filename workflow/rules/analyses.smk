# The analyses beyond the plan: each one job over its studies' exports.
ANALYSES = config["analyses"]


def _exports(names) -> list:
    return [export_dir(n, s) for n in names for s in seeds_of(n)]


ANALYSIS_OUTPUTS = {
    "evidence": lambda: [f"{ANALYSES['evidence']['out']}/{f}" for f in ("evidence.json", "claims.md")],
    "structures": lambda: [f"{ANALYSES['structures']['out']}/structures.{x}" for x in ("json", "md", "png")],
    "ghost": lambda: [ANALYSES["ghost"]["out"]],
    "reference_figures": lambda: [f"{ANALYSES['reference_figures']['out']}/evolution.json"],
}


rule evidence:
    # the per-seed files it keeps (seed<N>.json) are reused when their options match: delete them to measure again
    input:
        [ancient(f"{d}/export.json") for d in _exports(ANALYSES["evidence"]["studies"])],
    output:
        ANALYSIS_OUTPUTS["evidence"](),
    params:
        command=f"{TT_JAX} evidence",
        runs=" ".join(_exports(ANALYSES["evidence"]["studies"])),
        out=ANALYSES["evidence"]["out"],
    log:
        "logs/analyses/evidence.log",
    threads: resources_of("analysis")["cpus_per_task"]
    resources:
        **resources_of("analysis"),
    shell:
        "{params.command} {params.runs} --out {params.out} > {log} 2>&1"


rule structures:
    input:
        [ancient(f"{d}/export.json") for d in _exports(ANALYSES["structures"]["studies"])],
    output:
        ANALYSIS_OUTPUTS["structures"](),
    params:
        command=f"{TT_JAX} structures",
        runs=" ".join(_exports(ANALYSES["structures"]["studies"])),
        out=ANALYSES["structures"]["out"],
    log:
        "logs/analyses/structures.log",
    threads: resources_of("analysis")["cpus_per_task"]
    resources:
        **resources_of("analysis"),
    shell:
        "{params.command} {params.runs} --out {params.out} > {log} 2>&1"


rule ghost:
    input:
        [ancient(f"{d}/export.json") for d in _exports(ANALYSES["ghost"]["studies"])],
    output:
        ANALYSIS_OUTPUTS["ghost"](),
    params:
        command=f"{TT_JAX} pce-ghost",
        runs=" ".join(_exports(ANALYSES["ghost"]["studies"])),
        shifts=ANALYSES["ghost"]["shifts"],
        ghost=ANALYSES["ghost"]["ghost"],
    log:
        "logs/analyses/ghost.log",
    threads: resources_of("analysis")["cpus_per_task"]
    resources:
        **resources_of("analysis"),
    shell:
        "{params.command} --runs {params.runs} --shifts {params.shifts} --ghost {params.ghost} "
        "--out {output} > {log} 2>&1"


rule reference_figures:
    input:
        ancient(exported(ANALYSES["reference_figures"]["study"], ANALYSES["reference_figures"]["seed"])),
    output:
        ANALYSIS_OUTPUTS["reference_figures"](),
    params:
        command=f"{TT_JAX} figures",
        run=export_dir(ANALYSES["reference_figures"]["study"], ANALYSES["reference_figures"]["seed"]),
        out=ANALYSES["reference_figures"]["out"],
    log:
        "logs/analyses/reference_figures.log",
    resources:
        **resources_of("analysis"),
    shell:
        "{params.command} {params.run} --out {params.out} --only evolution > {log} 2>&1"
