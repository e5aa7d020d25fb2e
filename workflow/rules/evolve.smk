# evolve: one job per group of seeds (tt-jax evolve --seeds), resuming the run folders where they exist;
# export: one job per seed (tt-jax export). Where a study's export exists and rerun_evolution is false, the
# export has no input, so neither rule runs for that seed.

for _name, _study in STUDIES.items():
    for _g, _seeds in enumerate(groups(_name)):

        rule:
            name:
                f"evolve_{_name}_{_g}"
            output:
                [evolved(_name, s) for s in _seeds],
            params:
                seeds=",".join(map(str, _seeds)),
                out=_study["runs"],
                first=run_dir(_name, _seeds[0]),
                generations=_study["generations"],
                config=f"--config {repo_file(_study['config'])}" if _study["config"] else "",
                # a study folder's runs carry its registered plan's hash (tt_jax.study.seeds.checked_run)
                plan=f"--plan {FOLDERS[_name].plan}" if _name in FOLDERS else "",
            log:
                f"logs/evolve/{_name}_group{_g}.log",
            threads: resources_of("evolve")["cpus_per_task"]
            resources:
                **resources_of("evolve"),
            shell:
                EVOLVE_SHELL + "{params.config} {params.plan} $resume > {log} 2>&1 && touch {output}"

    rule:
        name:
            f"export_{_name}"
        input:
            lambda w, name=_name: export_input(name, w.seed),
        output:
            f"{_study['exports']}/seed{{seed,{one_of(seed_list(_study['seeds']))}}}/export.json",
        params:
            run=lambda w, name=_name: run_dir(name, w.seed),
            out=lambda w, name=_name: export_dir(name, w.seed),
            options=_study.get("export_options", ""),
        log:
            f"logs/export/{_name}_seed{{seed}}.log",
        resources:
            **resources_of("export"),
        shell:
            EXPORT_SHELL
