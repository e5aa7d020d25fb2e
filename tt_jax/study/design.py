"""A study as data (docs/studies.md): a folder `studies/NAME/` holding `study.yaml` (the arms and the rest of the
design) and `plan.json` (the hypotheses), registered by `plan.sha256` beside the plan before any of its seeds is
run (`tt-jax register`).

`load` reads and checks `study.yaml`; `check_plan` checks a plan against the study (the same arms with the same
seeds and configs, the generations, families, bands) and against the catalogs of the study's model, which the
caller passes in (the claims a paper-claim row may name, the per-seed measures a comparison may name). Every
fault is a `ConfigError` of one line that names the field. Model-free: a model's catalogs live in its study
plug (`plug`: `tt_jax.tasks.study_plug`, by the task the arms' configs name).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from tt_jax import tasks
from tt_jax.config import ConfigError, parse_json, read_text
from tt_jax.study import sequential

STUDY_FILE = "study.yaml"
PLAN_FILE = "plan.json"


@dataclass(frozen=True)
class Arm:
    """One arm: a config evolved over some seeds. `config` is "" (the default config), a config file's path, or
    a mapping of overrides of the default config (e.g. {"game": {"sensor_noise": 0.2}})."""
    name: str
    config: str | dict
    seeds: tuple[int, ...]


@dataclass(frozen=True)
class Study:
    folder: Path  # the study's folder as given (studies/NAME)
    name: str
    generations: int
    group_size: int
    runs: str  # run folders: RUNS/ARM/seed<N>
    exports: str  # exports: EXPORTS/ARM/seed<N>
    results: str  # the measured seeds and the decided tables
    export_options: str
    arms: tuple[Arm, ...]
    # a study whose plan is a registered catalog (the confirmatory plan: its claims, families and seed sets), read
    # from `plan_file` at its seed set `plan_set`, as the flow reads any plan (flow.catalog_design)
    plan_file: Path | None = None
    plan_set: str | None = None
    addendum: Path | None = None  # a registered addendum to the plan: one untested claim measured and decided
    compare: tuple[tuple[str, str], ...] = ()  # (label, results.json) whose words comparison.md sets beside
    flat: bool = False  # one arm, without an arm folder: RUNS/seed<N> and EXPORTS/seed<N> (the committed docs/runs)
    runs_record_plan: bool = True  # whether each run's manifest carries the plan's hash (seeds.checked_run)
    listed: tuple[tuple[int, str], ...] = ()  # exports named one by one, (seed, path): tt-jax confirm RUN...
    named: str | None = None  # the folder as its study.yaml names it, where it is read from elsewhere (`_root`)

    @property
    def recorded(self) -> str:
        """The study's folder as its results record it: as its study.yaml names it."""
        return self.named or str(self.folder)

    @property
    def plan(self) -> Path:
        return self.plan_file if self.plan_file is not None else self.folder / PLAN_FILE

    @property
    def seeds(self) -> list[int]:
        return [s for arm in self.arms for s in arm.seeds]

    def arm(self, name: str) -> Arm:
        return next(a for a in self.arms if a.name == name)

    def arm_of(self, seed: int) -> Arm:
        return next(a for a in self.arms if seed in a.seeds)

    def run_dir(self, arm: str, seed: int) -> str:
        return f"{self.runs}/seed{seed}" if self.flat else f"{self.runs}/{arm}/seed{seed}"

    def export_dir(self, arm: str, seed: int) -> str:
        if self.listed:
            return dict(self.listed)[seed]
        return f"{self.exports}/seed{seed}" if self.flat else f"{self.exports}/{arm}/seed{seed}"

    def arm_runs(self, arm: str) -> str:
        """The folder an arm's runs are evolved into (tt-jax evolve --out)."""
        return self.runs if self.flat else f"{self.runs}/{arm}"


@cache
def _schema(name: str) -> dict:
    return json.loads((Path(__file__).parent / "schemas" / f"{name}.schema.json").read_text(encoding="utf-8"))


def validate(data, name: str, where) -> None:
    """`data` against tt_jax/study/schemas/NAME.schema.json (the types, ranges, required and unknown fields), as
    the workflow's config is validated: the most relevant fault in one line naming its field. What a schema cannot
    say (seed ranges, seeds shared by arms, rows naming arms and families, the catalogs) is checked beside it."""
    import jsonschema

    errors = list(jsonschema.Draft202012Validator(_schema(name)).iter_errors(data))
    if errors:
        error = jsonschema.exceptions.best_match(errors)
        field = ".".join(str(p) for p in error.absolute_path)
        raise ConfigError(f"{where}: {field + ': ' if field else ''}{error.message} (docs/studies.md)")


def parse_seeds(spec, where: str) -> tuple[int, ...]:
    """'32-39', '32,35' or a YAML list of whole numbers >= 0: distinct, at least one, ranges in order."""
    if isinstance(spec, bool):
        raise ConfigError(f"{where}: expected seeds like 32-39, 32,35 or a list, got {spec!r}")
    if isinstance(spec, int):
        parts = [(spec, spec)]
    elif isinstance(spec, list):
        if not all(isinstance(s, int) and not isinstance(s, bool) for s in spec):
            raise ConfigError(f"{where}: a list of seeds holds whole numbers only, got {spec!r}")
        parts = [(s, s) for s in spec]
    elif isinstance(spec, str) and spec.strip():
        parts = []
        for part in spec.split(","):
            low, _, high = part.strip().partition("-")
            try:
                parts.append((int(low), int(high or low)))
            except ValueError:
                raise ConfigError(f"{where}: expected seeds like 32-39 or 32,35, got {spec!r}") from None
    else:
        raise ConfigError(f"{where}: an arm needs seeds (e.g. \"32-39\"), got {spec!r}")
    seeds = []
    for first, last in parts:
        if first < 0:
            raise ConfigError(f"{where}: seeds are whole numbers >= 0, got {first}")
        if last < first:
            raise ConfigError(f"{where}: {first}-{last} ends before it starts (write {last}-{first})")
        seeds += range(first, last + 1)
    if not seeds:
        raise ConfigError(f"{where}: an arm needs at least one seed")
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"{where}: a seed is listed twice in {spec!r}")
    return tuple(seeds)


def _read_yaml(path: Path) -> dict:
    import yaml

    if not path.is_file():
        raise ConfigError(f"no {STUDY_FILE} in {path.parent}; a study is a folder with {STUDY_FILE} and {PLAN_FILE} "
                          f"(docs/studies.md)")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        raise ConfigError(f"{path} is not YAML: {str(err).splitlines()[0]}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: expected a mapping of the study's fields (docs/studies.md)")
    return data




def load(folder, *, configs: bool = True) -> Study:
    """The study of `folder` (its study.yaml), checked field by field; the arms' configs against the model's
    config too, unless `configs` is False (a reader of the study's files alone, as its status, imports no
    model)."""
    folder = Path(folder)
    path = folder / STUDY_FILE
    data = _read_yaml(path)
    validate(data, "study", path)
    named = data["study"]
    root = _root(folder, Path(named))
    if Path(named) != folder and root is None:
        raise ConfigError(f"{path}: 'study' must be the study's folder as the workflow sees it ({str(folder)!r}), "
                          f"got {named!r}")
    generations, group, arms_data = data["generations"], data.get("group_size", 4), data["arms"]
    arms, owner = [], {}
    for name, spec in arms_data.items():
        where = f"{path}: arm {name!r}"
        seeds = parse_seeds(spec["seeds"], f"{where} seeds")
        for s in seeds:
            if s in owner:
                raise ConfigError(f"{path}: seed {s} is in arms {owner[s]!r} and {name!r}; arms are independent "
                                  f"samples and share no seed")
            owner[s] = name
        config = spec.get("config", "")
        config = {} if config is None or config == "" else config  # the default config: no overrides
        if configs:
            check_config(config, where)
        arms.append(Arm(name, config, seeds))
    text = lambda key, default: _text(data, key, default, path)
    flat = data.get("layout", "arms") == "flat"
    if flat and len(arms) != 1:
        raise ConfigError(f"{path}: layout: flat keeps one arm's seeds without an arm folder; the study has "
                          f"{len(arms)} arms (leave layout out)")
    catalog = data.get("catalog") or {}
    found = lambda p: p if root is None or Path(p).exists() else str(root / p)
    return Study(folder=folder, name=folder.name, generations=generations, group_size=group,
                 runs=text("runs", f"checkpoints/studies/{folder.name}"), exports=text("exports", f"{folder}/exports"),
                 results=text("results", f"{folder}/results"), export_options=text("export_options", ""),
                 arms=tuple(arms), plan_file=Path(found(catalog["plan"])) if catalog else None,
                 plan_set=catalog.get("set"),
                 addendum=Path(found(catalog["addendum"])) if catalog.get("addendum") else None,
                 compare=tuple((c["label"], found(c["results"])) for c in data.get("compare", [])), flat=flat,
                 runs_record_plan=catalog.get("runs_record_plan", True), named=None if root is None else named)


def _root(folder: Path, named: Path) -> Path | None:
    """The repository a study is read from while the workflow runs in another folder (snakemake --directory): an
    absolute `folder` that ends with the folder its study.yaml names; None otherwise. Its runs, exports and
    results are then the working folder's, and the files it reads (a catalog plan, an addendum, compared
    results) the working folder's where they exist there, else the repository's."""
    if not folder.is_absolute() or named.is_absolute() or folder.parts[-len(named.parts):] != named.parts:
        return None
    return Path(*folder.parts[:-len(named.parts)])


def task_of(configs: dict, where) -> str:
    """The model that arms evolve, from their configs ({arm: overrides or a config file's path}): each names its
    task (`"task"`; none: the turn-taking model's). A study compares arms of one model: arms of two are refused
    in one line."""
    named = {}
    for arm, config in configs.items():
        data = config if isinstance(config, dict) else parse_json(read_text(config))
        named[arm] = data.get("task", tasks.DEFAULT) if isinstance(data, dict) else tasks.DEFAULT
    if len(set(named.values())) > 1:
        raise ConfigError(f"{where}: arms of different models ({', '.join(f'{a}: {t}' for a, t in named.items())}); "
                          f"a study compares arms of one model")
    return next(iter(named.values()), tasks.DEFAULT)


def plug(study: Study):
    """The study plug of the study's model (`tt_jax.tasks.study_plug`), checked and with its defaults
    (`tt_jax.study.plugs`): its catalogs, its measurement, its plan template."""
    from tt_jax.study import plugs

    return plugs.of(tasks.study_plug(task_of({a.name: a.config for a in study.arms}, study.folder)))


def _text(data: dict, key: str, default: str, path: Path) -> str:
    value = data.get(key, default)
    value = default if value is None else value
    if not isinstance(value, str) or (key != "export_options" and not value.strip()):
        raise ConfigError(f"{path}: {key!r} must be a path (text), got {value!r}")
    return value


def check_config(config, where: str) -> None:
    """An arm's config: a config file that loads, or overrides that make a valid config ({} the default)."""
    if isinstance(config, str):
        if not Path(config).is_file():
            raise ConfigError(f"{where}: config file {config} does not exist; 'config' is a config file's path, a "
                              f"mapping of overrides, or left out for the default config")
        tasks.load_config(config)
        return
    if not isinstance(config, dict):
        raise ConfigError(f"{where}: 'config' is a config file's path, a mapping of overrides or left out (the "
                          f"default config), got {config!r}")
    try:
        tasks.config_from_dict(config)
    except ConfigError as err:
        raise ConfigError(f"{where} config: {err}") from None


# --- the plan against the study ----------------------------------------------------------------------------

def check_plan(study: Study, plan: dict, claims: dict, measures: dict) -> None:
    """`plan` (plan.json, loaded) fits `study` and names only what the catalogs hold: `claims` maps a paper
    claim's name to its registered spec (direction, null, band, kind, family of the catalog), `measures` maps a
    per-seed measure's name to its description."""
    where = study.plan
    validate(plan, "plan", where)
    if "arms" in plan or "generations" in plan:
        check_repeated_design(study, plan)
    arms = {a.name: a for a in study.arms}
    families = plan["families"]
    sizes = {len(a.seeds) for a in study.arms}
    if "sequential" in plan:
        if len(sizes) != 1:
            raise ConfigError(f"{where}: a sequential plan's arms list the same number of seeds (the last look), "
                              f"got {sorted(sizes)}")
        sequential.design(plan, sizes.pop(), where)
    names = set()
    for row in plan["claims"]:
        at = f"{where}: claim {row['name']!r}"
        if row["name"] in names:
            raise ConfigError(f"{at} is named twice")
        names.add(row["name"])
        if row["kind"] == "not tested":  # registered and left undecided: in no family, naming no measure
            if row["family"] is not None:
                raise ConfigError(f"{at}: a \"not tested\" row is in no family (family: null)")
            continue
        if row["family"] not in families:
            raise ConfigError(f"{at}: family {row['family']!r} is not one of the plan's families {sorted(families)}")
        if row["kind"] == "paper":
            if row["claim"] not in claims:
                raise ConfigError(f"{at}: unknown paper claim {row['claim']!r}; the catalog holds "
                                  f"{', '.join(sorted(claims))}")
            if row["arm"] not in arms:
                raise ConfigError(f"{at}: arm {row['arm']!r} is not one of the study's arms {sorted(arms)}")
        else:
            if row["measure"] not in measures:
                raise ConfigError(f"{at}: unknown measure {row['measure']!r}; the catalog holds "
                                  f"{', '.join(sorted(measures))} (docs/studies.md)")
            if row["arms"][0] == row["arms"][1]:
                raise ConfigError(f"{at}: 'arms' is [X, Y], two different arms (the shift is X - Y)")
            for a in row["arms"]:
                if a not in arms:
                    raise ConfigError(f"{at}: arm {a!r} is not one of the study's arms {sorted(arms)}")


def looks(study: Study, plan: dict) -> dict:
    """The plan's looks ({looks, spending, alphas}; one look at every seed where the plan declares none)."""
    return sequential.design(plan, max(len(a.seeds) for a in study.arms), study.plan)


def check_repeated_design(study: Study, plan: dict) -> None:
    """A self-contained plan (the noise study's) repeats the study's arms, seeds, configs and generations: they
    must be the study's. A plan written by tt-jax new-study repeats nothing: it takes them from study.yaml,
    and its hash covers both files."""
    where = study.plan
    for key in ("arms", "generations"):
        if key not in plan:
            raise ConfigError(f"{where}: a plan that repeats the design holds both 'arms' and 'generations'; or "
                              f"leave both out and the plan takes them from {STUDY_FILE}")
    arms = plan["arms"]
    if not isinstance(arms, dict):
        raise ConfigError(f"{where}: 'arms' maps each arm to its seeds and config")
    if sorted(arms) != sorted(a.name for a in study.arms):
        raise ConfigError(f"{where}: the plan's arms {sorted(arms)} are not the study's "
                          f"{sorted(a.name for a in study.arms)}")
    for arm in study.arms:
        registered = arms[arm.name]
        seeds = parse_seeds(registered.get("seeds") if isinstance(registered, dict) else None,
                            f"{where}: arm {arm.name!r} seeds")
        if sorted(seeds) != sorted(arm.seeds):
            raise ConfigError(f"{where}: arm {arm.name!r} registers seeds {span(seeds)}, the study runs "
                              f"{span(arm.seeds)}; the study's seeds must be the plan's")
        if (registered.get("config") or {}) != (arm.config or {}):
            raise ConfigError(f"{where}: arm {arm.name!r} registers config {registered.get('config', '')!r}, the "
                              f"study's is {arm.config!r}")
    if plan["generations"] != study.generations:
        raise ConfigError(f"{where}: the plan registers {plan['generations']} generations, {study.folder / STUDY_FILE} "
                          f"asks for {study.generations}")


def span(seeds) -> str:
    """Seeds as a message writes them: 32-39 for a run of seeds, else 32,35,40."""
    seeds = sorted(seeds)
    if seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else str(seeds[0])
    return ",".join(map(str, seeds))
