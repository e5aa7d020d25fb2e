"""The layers of README's Layout and docs/extending.md as the imports show them: model -> batch -> tasks -> GA -> run ->
analysis -> cli, arrows pointing left only, and no import cycle between modules. A model's task module
(tt_jax/model/task.py, tt_jax/pce/task.py) lives in its model's folder but in the tasks layer, above the batch
layer it calls. Read from the source (ast), imports inside functions included, so a late import cannot hide an
upward arrow or a circle."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "tt_jax"

# the longest matching prefix decides a module's layer; every module of tt_jax must match one
LAYERS = {
    "tt_jax": 0,  # the package root: only the CPU device count, before JAX starts
    "tt_jax.config": 0,
    "tt_jax.model": 0,
    "tt_jax.pce": 0,  # the perceptual crossing model: config, model, its evaluation and the published runs
    "tt_jax.batch": 1,
    "tt_jax.tasks": 2,  # the task protocol and the registry: the GA, run loop and archive take a task
    "tt_jax.model.task": 2,  # the turn-taking task, beside its model (each model's face to the layers above)
    "tt_jax.pce.task": 2,  # the perceptual crossing task, beside its model
    "tt_jax.ga": 3,
    "tt_jax.run": 4,
    "tt_jax.analysis": 5,
    "tt_jax.report": 6,
    "tt_jax.cli": 6,
}
NAMES = ("model", "batch", "tasks", "GA", "run", "analysis", "cli")

# (importer, imported) pairs allowed although they point up: none today. Add one only with the reason beside it.
KNOWN_UPWARD: set[tuple[str, str]] = set()


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def layer(module: str) -> int:
    matches = [prefix for prefix in LAYERS if module == prefix or module.startswith(prefix + ".")]
    assert matches, f"{module} is in no layer of LAYERS; add its package there"
    return LAYERS[max(matches, key=len)]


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

# a model registered in tt_jax.tasks needs no line in LAYERS: its folder is in the model layer, its task.py in
# the task layer (docs/extending.md: a new model is one folder and its entry in the registry)
for _task in sorted(m for m in GRAPH["tt_jax.tasks"] if m.endswith(".task")):
    LAYERS.setdefault(_task.rpartition(".")[0], 0)
    LAYERS.setdefault(_task, 2)


def test_every_module_has_a_layer():
    for module in MODULES:
        layer(module)
    assert {"tt_jax.batch.evaluate", "tt_jax.tasks", "tt_jax.ga", "tt_jax.run.archive", "tt_jax.cli.evolve"} <= set(MODULES)


def test_imports_point_to_the_same_or_a_lower_layer():
    upward = sorted(
        f"{module} ({NAMES[layer(module)]}) imports {target} ({NAMES[layer(target)]})"
        for module, targets in GRAPH.items() for target in targets
        if layer(target) > layer(module) and (module, target) not in KNOWN_UPWARD
    )
    assert not upward, "imports from a higher layer:\n" + "\n".join(upward)


def test_known_upward_imports_are_still_there():
    stale = sorted(f"{a} -> {b}" for a, b in KNOWN_UPWARD if b not in GRAPH.get(a, ()))
    assert not stale, f"remove from KNOWN_UPWARD, they are gone: {stale}"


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
    assert layer("tt_jax.run.distributed") == 4 and layer("tt_jax.batch") == 1 and layer("tt_jax.report.page") == 6
    assert layer("tt_jax.pce.task") == 2 and layer("tt_jax.pce.model") == 0
    assert layer("tt_jax.model.task") == 2 and layer("tt_jax.model.game") == 0
    # each model's task is written beside its model, and the registry imports them all
    assert {"tt_jax.model.task", "tt_jax.pce.task"} <= GRAPH["tt_jax.tasks"]
    # the GA and the run loop reach a model only through the task layer
    for module in ("tt_jax.ga", "tt_jax.run.evolve"):
        assert not {m for m in GRAPH[module] if m.startswith(("tt_jax.model", "tt_jax.pce"))}, module
    # the two moves that keep the layers: the batch layer's placement helpers and the run folder's plain files
    assert "tt_jax.run.distributed" not in GRAPH["tt_jax.batch.evaluate"]
    assert "tt_jax.batch.placement" in GRAPH["tt_jax.run.distributed"]
    assert "tt_jax.run.archive" not in GRAPH["tt_jax.run.export"]
    assert {"tt_jax.run.export", "tt_jax.run.files"} <= GRAPH["tt_jax.run.archive"]


def test_public_names_stay_where_they_were():
    from tt_jax.batch import placement
    from tt_jax.run import archive, distributed, export, files

    assert (distributed.global_input, distributed.to_host, distributed.multi) == (
        placement.global_input, placement.to_host, placement.multi)
    for name in ("FORMAT", "VERSION", "METRICS", "ArchiveError", "is_run", "read_config", "read_manifest",
                 "read_metrics"):
        assert getattr(archive, name) is getattr(files, name)
    assert export.ArchiveError is archive.ArchiveError and callable(archive.open_run)
