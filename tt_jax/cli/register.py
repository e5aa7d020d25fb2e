"""`scripts/register.py studies/NAME`: register a study's plan before any of its seeds runs (docs/studies.md).

Checks study.yaml and plan.json (the arms, their seeds and configs, the claims against the catalogs, the bands),
refuses if a run or an export of any of the study's seeds exists, and writes plan.sha256 beside the plan. A plan
already registered is checked against its hash: the same plan is registered already (exit 0), a changed one is
refused."""

from __future__ import annotations

import json
from pathlib import Path

from tt_jax.cli import durations
from tt_jax.cli.args import guarded, Parser
from tt_jax.config import ConfigError
from tt_jax.run.files import write_atomic
from tt_jax.study import design
from tt_jax.study.plan import sha256
from tt_jax.turn_taking.analysis import study as tt_study


def main(argv=None) -> int:
    p = Parser(prog="register.py", writes="STUDY/plan.sha256 (the plan's SHA-256), nothing else",
               takes=durations.takes("register", "for the smoke study (it validates it and loads the claim catalog)"),
               description="Register a study's plan: validate the study and its plan and commit the plan's hash "
                           "before any of its seeds is evolved (docs/studies.md).")
    p.add_argument("study", type=Path, help="the study's folder (studies/NAME, holding study.yaml and plan.json)")
    args = p.parse_args(argv)

    def body() -> int:
        study = design.load(args.study)
        plan = read_plan(study.plan)
        tt_study.check(study, plan)
        hash_file = study.plan.with_suffix(".sha256")
        have = sha256(study.plan)
        if hash_file.exists():
            want = hash_file.read_text().split()[0] if hash_file.read_text().split() else ""
            if want != have:
                raise ConfigError(f"{study.plan} changed after it was registered (SHA-256 {have[:12]}..., registered "
                                  f"{want[:12]}...); restore it with git, or register the new hypotheses as a new "
                                  f"study with fresh seeds")
            print(f"{study.plan} is registered already ({have[:12]}...)")
            return 0
        for arm in study.arms:
            for seed in arm.seeds:
                places = (("run", study.run_dir(arm.name, seed)), ("export", study.export_dir(arm.name, seed)))
                for what, folder in places:
                    if Path(folder).exists():
                        raise ConfigError(f"seed {seed} of arm {arm.name!r} already has a {what} ({folder}); a plan "
                                          f"is registered before any of its seeds runs: choose fresh seeds")
        write_atomic(hash_file, have + "\n")
        arms = ", ".join(f"{a.name} ({design.span(a.seeds)})" for a in study.arms)
        print(f"registered {study.plan}: SHA-256 {have}; {len(plan['claims'])} claims on arms {arms}. Commit "
              f"{hash_file} now, before the first run: snakemake --configfile {study.folder / design.STUDY_FILE} -c 2")
        return 0

    return guarded("register.py", body)


def read_plan(path: Path) -> dict:
    if not path.is_file():
        raise ConfigError(f"no plan at {path}; a study's hypotheses are its plan.json (docs/studies.md)")
    try:
        plan = json.loads(path.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path} is not JSON: {err}") from None
    if not isinstance(plan, dict):
        raise ConfigError(f"{path}: expected a JSON object (docs/studies.md)")
    return plan
