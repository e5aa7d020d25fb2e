# measure: one job per seed of a study with a plan (tt-jax confirm --measure-only: the plan's seed<N>.json
# and the addendum's attractors/seed<N>.json); decide: one job per study (results.json and its tables).
# Inputs are `ancient`: a fresh clone's file times say nothing about which file was made from which.

for _name, _study in STUDIES.items():
    if "plan" not in _study:
        continue
    _plan = _study["plan"]

    rule:
        name:
            f"measure_{_name}"
        input:
            export=lambda w, name=_name: ancient(exported(name, w.seed)),
            plan=ancient(repo_file(_plan["file"])),
            addendum=ancient(repo_file(_plan["addendum"])),
        output:
            f"{_plan['results']}/seed{{seed,{one_of(seed_list(_study['seeds']))}}}.json",
            f"{_plan['results']}/attractors/seed{{seed}}.json",
        params:
            command=f"{TT_JAX} confirm",
            run=lambda w, name=_name: export_dir(name, w.seed),
            set=_plan["set"],
            out=_plan["results"],
        log:
            f"logs/measure/{_name}_seed{{seed}}.log",
        threads: resources_of("measure")["cpus_per_task"]
        resources:
            **resources_of("measure"),
        shell:
            "{params.command} {params.run} --set {params.set} --out {params.out} --plan {input.plan} "
            "--addendum {input.addendum} --measure-only > {log} 2>&1"

    _compare = ""
    _compared = []
    if _plan.get("compare"):
        _compared = [repo_file(_plan["compare"])]
        _compare = f"--compare {_compared[0]}"
        if _plan.get("compare_exploratory"):
            _other = plan_of(_plan["compare_exploratory"])["results"] + "/results.json"
            _compared.append(_other)
            _compare += f" --compare-exploratory {_other}"

    rule:
        name:
            f"decide_{_name}"
        input:
            measured=[ancient(f) for s in seed_list(_study["seeds"]) for f in measured(_name, s)],
            exports=[ancient(exported(_name, s)) for s in seed_list(_study["seeds"])],
            # the earlier rule's words are frozen (earlier_rule.json); the exploratory set's results.json is made by
            # decide_exploratory: not ancient, so that forcing that rule also decides this set again
            compared=_compared,
            plan=ancient(repo_file(_plan["file"])),
            addendum=ancient(repo_file(_plan["addendum"])),
        output:
            decided(_name),
        params:
            command=f"{TT_JAX} confirm",
            runs=" ".join(export_dir(_name, s) for s in seed_list(_study["seeds"])),
            set=_plan["set"],
            out=_plan["results"],
            compare=_compare,
        log:
            f"logs/decide/{_name}.log",
        resources:
            **resources_of("decide"),
        shell:
            "{params.command} {params.runs} --set {params.set} --out {params.out} --plan {input.plan} "
            "--addendum {input.addendum} {params.compare} > {log} 2>&1"
