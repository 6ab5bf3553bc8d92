"""The house: modules of a readable size, no import cycle, no private name used across modules."""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import robustness_cli

PACKAGE = Path(robustness_cli.__file__).parent
MAX_LINES = 600


def modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        yield ".".join(parts), path


@functools.cache
def syntax(path: Path) -> ast.Module:
    return ast.parse(path.read_text())


def imports(name: str, path: Path):
    """(module imported, names taken from it) for every import of the package in ``path``,
    inside functions too."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    for node in ast.walk(syntax(path)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "robustness_cli":
                continue
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                if (PACKAGE.parent / (sub.replace(".", "/") + ".py")).exists() or \
                        (PACKAGE.parent / sub.replace(".", "/")).is_dir():
                    yield sub, None
                else:
                    yield target, alias.name
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "robustness_cli":
                    yield alias.name, None


def test_no_module_is_over_600_lines():
    long = {name: n for name, path in modules() if (n := len(path.read_text().splitlines())) > MAX_LINES}
    assert not long, long


def test_no_private_name_is_imported_from_another_module():
    private = [(name, target, taken) for name, path in modules() for target, taken in imports(name, path)
               if taken is not None and taken.startswith("_") and target != name]
    assert not private, private


def test_no_private_attribute_of_another_module_is_used():
    known = {name for name, _ in modules()}
    found = []
    for name, path in modules():
        aliases = {}
        tree = syntax(path)
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                for alias in node.names:
                    aliases[alias.asname or alias.name] = alias.name
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.attr.startswith("_") and not node.attr.startswith("__") \
                    and node.value.id in aliases and any(k.endswith("." + aliases[node.value.id]) for k in known):
                found.append((name, f"{node.value.id}.{node.attr}"))
    assert not found, found


def import_graph() -> dict:
    """module -> the package modules it imports (a module's own package excluded: importing a
    sibling through its package runs the package first, which Python allows)."""
    graph = {}
    names = {name for name, _ in modules()}
    for name, path in modules():
        deps = set()
        for target, _ in imports(name, path):
            while target not in names and "." in target:
                target = target.rsplit(".", 1)[0]
            if target in names and target != name and not name.startswith(target + "."):
                deps.add(target)
        graph[name] = deps
    return graph


def cycles_of(graph: dict) -> list:
    state, stack, cycles = {}, [], []

    def visit(n):
        state[n] = "open"
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == "open":
                cycles.append(stack[stack.index(m):] + [m])
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = "done"

    for n in sorted(graph):
        if n not in state:
            visit(n)
    return cycles


def test_the_import_graph_is_read_with_lazy_imports():
    graph = import_graph()
    assert "robustness_cli.batch.cluster" in graph["robustness_cli.batch.sweep"]  # imported inside run()
    assert "robustness_cli.batch.grid" in graph["robustness_cli.batch.cluster"]
    assert cycles_of({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]


def test_there_is_no_import_cycle():
    cycles = cycles_of(import_graph())
    assert not cycles, cycles
