# The workflow's config (config/config.yaml, config/smoke.yaml, or a study's study.yaml merged over it), checked
# before any job is built (workflow/rules/checks.smk; the Snakemake workflow catalog's convention). What a schema
# cannot say (a seed range's order, a plan's seed set, files that must exist, two studies in one folder) is
# checked beside it, in the same place.
$schema: "https://json-schema.org/draft/2020-12/schema"
type: object
properties:
  group_size:
    type: integer
    minimum: 1
    description: seeds evolved in one program, one job
  rerun_evolution:
    # --config rerun_evolution=true arrives as the text "true"; checks.smk makes it a boolean
    oneOf:
      - {type: boolean}
      - {enum: ["true", "false", "True", "False"]}
  run_uncommitted:
    # as rerun_evolution: true or false, or that text from the command line
    oneOf:
      - {type: boolean}
      - {enum: ["true", "false", "True", "False"]}
  targets:
    type: object
    properties:
      studies: {type: array, items: {type: string}}
      analyses: {type: array, items: {type: string}}
    required: [studies, analyses]
  studies:
    type: object
    additionalProperties:
      type: object
      properties:
        config: {type: string}
        seeds:
          oneOf:
            - {type: string, minLength: 1}
            - {type: integer, minimum: 0}
            - {type: array, items: {type: integer, minimum: 0}, minItems: 1}
        generations: {type: integer, minimum: 1}
        runs: {type: string, minLength: 1}
        exports: {type: string, minLength: 1}
        export_options: {type: string}
        study: {type: string, minLength: 1, description: "a study folder (study.yaml): the study's seeds, runs, exports and registered plan"}
      # either `study` alone, or config, seeds, generations, runs and exports (checks.smk says which is missing)
      additionalProperties: false
  analyses:
    type: object
  resources:
    type: object
    additionalProperties:
      type: object
      properties:
        runtime: {type: integer, minimum: 1}
        mem_mb: {type: integer, minimum: 1}
        cpus_per_task: {type: integer, minimum: 1}
      required: [runtime, mem_mb, cpus_per_task]
required: [group_size, rerun_evolution, resources]
