"""The layers of docs/extending.md as the imports show them, with no exception: every import of tt_jax points to
its own layer or a lower one, no model imports another, the model-free layers import no model (the registry
names them), every model's folder has the same shape, and no two modules import each other in a
circle. Read from the source (ast), imports inside functions included, so a late import cannot hide an upward
arrow or a circle."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "tt_jax"

# lowest first. A model's folder spans four of them (ROLES); everything else is model-free (SHARED)
ORDER = ("base", "model", "batch", "task", "registry", "GA", "run", "study", "analysis", "model study", "front")
ROLES = {  # the parts of a model's folder, the same for every model
    "config": "model",  # every number of the model
    "model": "model",  # the equations
    "batch": "batch",  # its games in compiled batches
    "task": "task",  # its face to the engine (tt_jax.protocol)
    "analysis": "analysis",  # its re-analyses of archived runs
    "study": "model study",  # its study plug (study/plug.py: measures, claims, tables; tt_jax.tasks.study_plug)
}
OPTIONAL = {"study"}  # a model without one cannot be a study, and registration says so
SHARED = {  # the longest matching prefix decides
    "tt_jax": "base",  # the package root: reproducible(), the instruction set and the CPU devices
    "tt_jax.data": "base",  # the files the package reads at run time, the one copy of each
    "tt_jax.config": "base",  # what every task's config shares
    "tt_jax.protocol": "base",  # the Task protocol and the Evaluation record
    "tt_jax.placement": "base",  # arrays over devices and processes
    "tt_jax.durations": "base",  # how long the commands take, read from the committed measurements
    "tt_jax.tasks": "registry",  # the models by name, from their entry points
    "tt_jax.ga": "GA",
    "tt_jax.run": "run",  # the run loop, the evaluator, the archive, export
    "tt_jax.study": "study",  # the plan, the decision rule, windows, statistics, what analyses write
    "tt_jax.workflow": "study",  # a study's workflow files, shipped with the package (tt-jax study run)
    "tt_jax.report": "front",
    "tt_jax.cli": "front",
    "tt_jax.__main__": "front",  # python -m tt_jax COMMAND: the console script
}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
# a model is a folder of tt_jax with a task.py: its own name, nothing to add here
MODEL_FOLDERS = sorted(p.parent.name for p in PACKAGE.glob("*/task.py"))


def model_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in MODEL_FOLDERS else None


def layer(module: str) -> int:
    if model_of(module):
        parts = module.split(".")
        role = parts[2] if len(parts) > 2 else "model"  # the folder's __init__: its docstring
        assert role in ROLES, f"{module}: a model's folder holds only {', '.join(ROLES)} (docs/extending.md)"
        return ORDER.index(ROLES[role])
    matches = [prefix for prefix in SHARED if module == prefix or module.startswith(prefix + ".")]
    assert matches, f"{module} is in no layer; add its package to SHARED"
    return ORDER.index(SHARED[max(matches, key=len)])


def imports(module: str) -> set[str]:
    """The modules of tt_jax that `module` imports anywhere in its file: `from P import name` counts as P.name
    where that is a module, else as P; relative imports are resolved against the module's package."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            for alias in node.names:
                sub = f"{base}.{alias.name}"
                found.add(sub if sub in MODULES else base)
    return {name for name in found if name in MODULES and name != module}


GRAPH = {module: imports(module) for module in MODULES}


def upward(graph: dict[str, set[str]]) -> list[str]:
    return sorted(f"{module} ({ORDER[layer(module)]}) imports {target} ({ORDER[layer(target)]})"
                  for module, targets in graph.items() for target in targets if layer(target) > layer(module))


def crossings(graph: dict[str, set[str]]) -> list[str]:
    """Imports from one model into another, and from a model-free module into a model (the front end, cli and
    report, may use any; the registry names the models' tasks as strings and imports none)."""
    found = []
    for module, targets in graph.items():
        for target in targets:
            home, there = model_of(module), model_of(target)
            if there is None or home == there or layer(module) == ORDER.index("front"):
                continue
            found.append(f"{module} imports {target}")
    return sorted(found)


def test_every_module_has_a_layer():
    for module in MODULES:
        layer(module)
    assert {"tt_jax.turn_taking.batch.evaluate", "tt_jax.tasks", "tt_jax.ga", "tt_jax.run.archive",
            "tt_jax.cli.evolve", "tt_jax.study.decision"} <= set(MODULES)
    assert MODEL_FOLDERS == ["pce", "turn_taking"]


def test_imports_point_to_the_same_or_a_lower_layer():
    found = upward(GRAPH)
    assert not found, "imports from a higher layer:\n" + "\n".join(found)


def test_models_are_apart_and_the_engine_is_model_free():
    found = crossings(GRAPH)
    assert not found, "imports across a model's folder:\n" + "\n".join(found)


def test_every_model_has_the_same_shape():
    for name in MODEL_FOLDERS:
        folder = PACKAGE / name
        have = {p.stem for p in folder.glob("*.py") if p.stem != "__init__"} | {
            p.name for p in folder.iterdir() if p.is_dir() and (p / "__init__.py").is_file()}
        assert set(ROLES) - OPTIONAL <= have <= set(ROLES), f"tt_jax/{name}: {sorted(have)}, expected {sorted(ROLES)}"


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of `graph` as [m0, m1, ..., m0], or None (depth-first search)."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for target in sorted(graph[node]):
            if state.get(target) == 1:
                return path[path.index(target):] + [target]
            if target not in state and (cycle := visit(target)):
                return cycle
        path.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (cycle := visit(node)):
            return cycle
    return None


def test_no_import_cycle():
    cycle = find_cycle(GRAPH)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_checks_catch_what_they_are_for():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None
    assert [ORDER[layer(m)] for m in ("tt_jax.turn_taking.model.game", "tt_jax.pce.model.dynamics",
                                       "tt_jax.turn_taking.config", "tt_jax.pce.batch.evaluate", "tt_jax.pce.task",
                                       "tt_jax.run.evaluator", "tt_jax.study.plan",
                                       "tt_jax.turn_taking.analysis.virtual", "tt_jax.turn_taking.study.evidence",
                                       "tt_jax.cli.confirm")] == [
        "model", "model", "model", "batch", "task", "run", "study", "analysis", "model study", "front"]
    # a model's study plug is above its analyses, and no analysis imports it
    assert upward({"tt_jax.turn_taking.analysis.attractors": {"tt_jax.turn_taking.study.rows"}})
    # what the two rules refuse
    assert upward({"tt_jax.turn_taking.model.game": {"tt_jax.turn_taking.batch.replay"}})
    assert upward({"tt_jax.turn_taking.task": {"tt_jax.protocol"}, "tt_jax.protocol": {"tt_jax.tasks"}})
    assert crossings({"tt_jax.pce.task": {"tt_jax.turn_taking.task"}})
    assert crossings({"tt_jax.run.evolve": {"tt_jax.turn_taking.config"}})
    assert crossings({"tt_jax.tasks": {"tt_jax.pce.model.dynamics"}})
    assert crossings({"tt_jax.tasks": {"tt_jax.pce.task"}})
    assert not crossings({"tt_jax.cli.report": {"tt_jax.pce.batch.trace"}})
    # the registry imports no model: it names each model's task ("module:attribute") and loads it when asked
    assert GRAPH["tt_jax.tasks"] <= {"tt_jax.config", "tt_jax.protocol"}
    # the two moves that keep the layers: the placement helpers and the run folder's plain files
    assert "tt_jax.run.distributed" not in GRAPH["tt_jax.turn_taking.batch.evaluate"]
    assert "tt_jax.placement" in GRAPH["tt_jax.run.distributed"]
    assert "tt_jax.run.archive" not in GRAPH["tt_jax.run.export"]
    assert {"tt_jax.run.export", "tt_jax.run.files"} <= GRAPH["tt_jax.run.archive"]


def test_public_names_stay_where_they_were():
    from tt_jax import placement
    from tt_jax.run import archive, distributed, export, files

    assert (distributed.global_input, distributed.to_host, distributed.multi) == (
        placement.global_input, placement.to_host, placement.multi)
    for name in ("FORMAT", "VERSION", "METRICS", "ArchiveError", "is_run", "read_config", "read_manifest",
                 "read_metrics"):
        assert getattr(archive, name) is getattr(files, name)
    assert export.ArchiveError is archive.ArchiveError and callable(archive.open_run)


def test_no_command_imports_another_commands_module():
    """A command line parses, calls and prints: what two commands share lives in the argument layer (args), the
    durations or below, never in another command's module (tt_jax.cli.TABLE names each command's)."""
    from tt_jax.cli import TABLE

    commands = {target.partition(":")[0] for target in TABLE.values()}
    found = sorted(f"{module} imports {target}" for module in commands for target in GRAPH[module]
                   if target in commands)
    assert not found, "commands importing another command:\n" + "\n".join(found)
