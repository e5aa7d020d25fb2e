"""What registration refuses and records (docs/studies.md, "Can it decide?"): a plan whose rows cannot be
decided at their seeds (n_min), whose simulated power is below 80 %, whose looks decide nothing, that has no power
source, or whose seeds were used before, is refused in one line unless the author says so (`--underpowered`,
`--no-power`, `--reuse-seeds`); what was said is recorded in the plan before it is hashed. Model-free."""

from __future__ import annotations

from pathlib import Path

from tt_jax.config import ConfigError
from tt_jax.study import design


def refusals(study: design.Study, plan: dict, *, t: dict, underpowered: bool, no_power: str | None,
             reuse_seeds: bool) -> dict:
    """Refuse the plan (ConfigError, one line) where registration's table `t` says it cannot decide what it
    registers and the author has not said so; else what is to be recorded: {short, weak, idle, reused}."""
    looks = t["looks"]["looks"]
    short = [r["name"] for r in t["rows"] if looks[-1] < r["n_min_last"]]
    if short and not underpowered and not set(short) <= set(plan.get("underpowered", [])):
        raise ConfigError(f"rows {', '.join(short)} have fewer seeds an arm ({looks[-1]}) than "
                          f"their n_min ({', '.join(str(r['n_min_last']) for r in t['rows'] if r['name'] in short)}"
                          f"): they cannot be decided. Add seeds, or register with --underpowered to say so")
    weak = [r["name"] for r in t["rows"] if r["power"] is not None and r["power"] < POWER and r["name"] not in short]
    if weak and not underpowered and not set(weak) <= set(plan.get("underpowered", [])):
        powers = ", ".join(f"{r['power']:.2f}" for r in t["rows"] if r["name"] in weak)
        raise ConfigError(f"rows {', '.join(weak)} have a simulated power below {POWER:g} ({powers}): add seeds, or "
                          f"register with --underpowered to say so")
    idle = undecidable_looks(t)
    if idle and not underpowered and not set(idle) <= set(plan.get("undecidable_looks", [])):
        raise ConfigError(f"looks {', '.join(map(str, idle))} ({', '.join(str(looks[k - 1]) for k in idle)} seeds an "
                          f"arm) can decide no row: every row's n_min at the look's alpha is more. Move the looks, or "
                          f"register with --underpowered to say so")
    if t["source"] is None and no_power is None and "no_power" not in plan:
        raise ConfigError("no power source: give --pilot STUDY (a decided study) or --assume ROW=EFFECT/SD, or "
                          "register with --no-power REASON to say why there is none")
    reused = reused_seeds(study)
    if reused and not reuse_seeds and "reuses_seeds" not in plan:
        raise ConfigError(f"seeds already used: {'; '.join(reused)}; seeds of one study must be fresh (the same seed "
                          f"starts from the same populations): choose others, or register with --reuse-seeds to say so")
    return dict(short=short, weak=weak, idle=idle, reused=reused)


def with_records(plan: dict, t: dict, *, found: dict, no_power: str | None, amends: str | None) -> dict:
    """The plan as it is registered: with the rows registered as underpowered, the looks that decide nothing, the
    reason there is no power source, the seeds it reuses, and the hash it amends (--amend), where any applies."""
    plan = dict(plan)
    short, weak, idle, reused = found["short"], found["weak"], found["idle"], found["reused"]
    if short or weak:
        named = set(short + weak) | set(plan.get("underpowered", []))
        plan["underpowered"] = [r["name"] for r in t["rows"] if r["name"] in named]  # in the plan's order
    if idle:
        plan["undecidable_looks"] = idle
    if t["source"] is None and "no_power" not in plan:
        plan["no_power"] = no_power
    if reused and "reuses_seeds" not in plan:
        plan["reuses_seeds"] = reused
    if amends is not None:  # --amend, before any data
        plan["amends"] = list(plan.get("amends", [])) + [amends]
    return plan


POWER = 0.8  # the power below which a row is refused unless --underpowered (OSF and AsPredicted ask for 80 %)


def undecidable_looks(t: dict) -> list[int]:
    """The looks (1-based) at which no row has as many seeds an arm as its n_min at the look's alpha."""
    looks = t["looks"]["looks"]
    return [k for k, n in enumerate(looks, start=1) if all(n < r["n_min_looks"][k - 1] for r in t["rows"])]


def reused_seeds(study: design.Study) -> list[str]:
    """Where the study's seeds were used before, for the same model: by another study of it beside this one (its
    folder's siblings' study.yaml) or by the model's committed runs (its plug's `used_seeds`: turn-taking's
    confirmatory seed sets, perceptual crossing's committed runs)."""
    mine = set(study.seeds)
    model = design.task_of({a.name: a.config for a in study.arms}, study.folder)
    out = []
    for other in sorted(Path(study.folder).parent.glob("*/" + design.STUDY_FILE)):
        if other.parent.resolve() == Path(study.folder).resolve():
            continue
        try:
            found = design.load(other.parent)
            seeds = found.seeds if design.task_of({a.name: a.config for a in found.arms}, other) == model else []
        except ConfigError:
            continue  # a study that does not load is not one whose seeds ran under this code
        shared = sorted(mine & set(seeds))
        if shared:
            out.append(f"{design.span(shared)} by {other.parent}")
    for name, seeds in design.plug(study).used_seeds().items():
        if mine & set(seeds):
            out.append(f"{design.span(sorted(mine & set(seeds)))} by {name}")
    return out


def existing_data(study: design.Study) -> str | None:
    """The first run or export of the study's seeds that exists, said in words; None where none does."""
    for arm in study.arms:
        for seed in arm.seeds:
            for what, folder in (("run", study.run_dir(arm.name, seed)), ("export", study.export_dir(arm.name, seed))):
                if Path(folder).exists():
                    return f"seed {seed} of arm {arm.name!r} already has a {what} ({folder})"
    return None

