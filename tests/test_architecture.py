"""The package's layout: no import cycle between modules, arrows between layers one way, small modules.

Imports inside functions count too: a cycle hidden in a function body is still a cycle.
"""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "wbc_kick"
#: Layers, lowest first: a module may import its own layer's modules and those of lower layers.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors", "arrays", "geometry", "stats", "paths"),
    ("model",),
    ("reach",),
    ("control", "perception", "sim"),
    ("session",),
    ("plots",),
    ("experiments", "bench"),
    ("cli",),
)
#: Packages a package must not import though the layering allows it: the controller sees the robot
#: only through :mod:`wbc_kick.model.sensors` (readings and ball estimates), never the simulator.
FORBIDDEN = {"control": ("sim", "perception", "session")}
MAX_LINES = 450
#: At most this many modules directly in wbc_kick/ (besides the subpackages).
MAX_TOP_LEVEL_MODULES = 8


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_only(tree: ast.Module) -> set[int]:
    """ids of the import nodes under ``if TYPE_CHECKING:`` (never executed, so no runtime edge)."""
    hidden: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
            hidden.update(id(child) for stmt in node.body for child in ast.walk(stmt))
    return hidden


def _imports(path: Path, modules: set[str], runtime_only: bool = True) -> set[str]:
    """Modules of wbc_kick that ``path`` imports anywhere in its body (functions included); with
    ``runtime_only`` the type-checking-only imports are left out."""
    found: set[str] = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    hidden = _type_only(tree) if runtime_only else set()
    for node in ast.walk(tree):
        if id(node) in hidden:
            continue
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names]
        else:
            continue
        found.update(name for name in names if name in modules)
    return found


def _graph(runtime_only: bool = True) -> dict[str, set[str]]:
    paths = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    modules = set(paths)
    return {name: _imports(path, modules, runtime_only) - {name} for name, path in paths.items()}


def _layer(module: str) -> int:
    parts = module.split(".")
    if len(parts) == 1:  # wbc_kick/__init__.py: the public API, above everything
        return len(LAYERS)
    for index, names in enumerate(LAYERS):
        if parts[1] in names:
            return index
    raise AssertionError(f"{module} is in no layer of {LAYERS}")


def test_no_import_cycle():
    graph = _graph()
    names = sorted(graph)
    index = {n: i for i, n in enumerate(names)}
    rows, cols = [], []
    for source, targets in graph.items():
        for target in targets:
            if target != "wbc_kick":  # importing the package's __init__ for __version__ is no edge back
                rows.append(index[source])
                cols.append(index[target])
    adjacency = csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(names), len(names)))
    count, labels = connected_components(adjacency, directed=True, connection="strong")
    cycles = [sorted(n for n, label in zip(names, labels, strict=True) if label == k) for k in range(count)]
    cycles = [c for c in cycles if len(c) > 1]
    assert not cycles, f"import cycles: {cycles}"


def test_layers_point_one_way():
    wrong = []
    for source, targets in _graph(runtime_only=False).items():
        for target in targets:
            if target != "wbc_kick" and _layer(target) > _layer(source):
                wrong.append(f"{source} → {target}")
    assert not wrong, "imports against the layering " + " → ".join("/".join(n) for n in LAYERS) + ":\n" + "\n".join(
        sorted(wrong))


def test_controller_does_not_see_the_simulator():
    wrong = [f"{source} → {target}" for source, targets in _graph().items() for target in targets
             if len(source.split(".")) > 1 and len(target.split(".")) > 1
             and target.split(".")[1] in FORBIDDEN.get(source.split(".")[1], ())]
    assert not wrong, "\n".join(sorted(wrong))


@pytest.mark.parametrize("folder", ["wbc_kick", "formulations"])
def test_no_module_over_450_lines(folder):
    long = {str(p.relative_to(ROOT)): n for p in (ROOT / folder).rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines (split by job): {long}"


def test_few_modules_at_the_top():
    top = sorted(p.name for p in PACKAGE.glob("*.py"))
    assert len(top) <= MAX_TOP_LEVEL_MODULES, top
