# The studies that name a study folder (config.yaml's `study:`), measured and decided by the one study flow, as
# any study is (tt-jax study FOLDER, docs/studies.md): measure, one job per seed (its RESULTS/seed<N>.json, and
# under an addendum the addendum's own file); decide, one job per study (results.json, its tables, the forest
# plot, the page, and comparison.md where the study compares its words with others').
# Inputs are `ancient`: a fresh clone's file times say nothing about which file was made from which.

# a compared results.json that another decide rule makes is not ancient, so that forcing that rule also decides
# the study that compares with it again; a frozen record (the earlier rule's words) is
_made = {f for other in FOLDERS for f in decided(other)}

for _name, _study in FOLDERS.items():
    _registered = [ancient(str(_study.plan))] + ([ancient(str(_study.addendum))] if _study.addendum else [])
    _compared = [f if f in _made else ancient(f) for _, f in _study.compare]

    rule:
        name:
            f"measure_{_name}"
        input:
            export=lambda w, name=_name: ancient(exported(name, w.seed)),
            registered=_registered,
        output:
            measured(_name, "{seed}"),
        wildcard_constraints:
            seed=one_of(seeds_of(_name)),
        params:
            command=f"{TT_JAX} study",
            study=study_folder(_name),
        log:
            f"logs/measure/{_name}_seed{{seed}}.log",
        threads: resources_of("measure")["cpus_per_task"]
        resources:
            **resources_of("measure"),
        shell:
            "{params.command} {params.study} --seeds {wildcards.seed} --measure-only > {log} 2>&1"

    rule:
        name:
            f"decide_{_name}"
        input:
            measured=[ancient(f) for s in seeds_of(_name) for f in measured(_name, s)],
            exports=[ancient(exported(_name, s)) for s in seeds_of(_name)],
            compared=_compared,
            registered=_registered,
        output:
            decided(_name),
        params:
            command=f"{TT_JAX} study",
            study=study_folder(_name),
        log:
            f"logs/decide/{_name}.log",
        resources:
            **resources_of("decide"),
        shell:
            "{params.command} {params.study} --no-progress > {log} 2>&1"
