"""Shape rules of the Python code, read from its syntax trees (docs/ARCHITECTURE.md, "The learner"):
no function takes more than five positional parameters, ``Trainer.run`` fits on a screen, and the
modules under ``python/`` import each other without a circle (imports inside functions count)."""

from __future__ import annotations

import ast
from pathlib import Path

PYTHON = Path(__file__).resolve().parents[2] / "python"
MAX_POSITIONAL = 5
"""Positional parameters a function may take (``self`` and ``cls`` not counted); more go keyword-only."""
MAX_RUN_LINES = 60
"""Lines of ``Trainer.run``, its signature and docstring included."""


def _trees(*, stubs: bool = False) -> dict[str, ast.Module]:
    """Every module under ``python/`` by dotted name (``dmtf.models`` for its ``__init__.py``); with
    ``stubs`` the native module too (its ``.pyi``), which other modules import."""
    trees = {}
    for path in sorted([*PYTHON.rglob("*.py"), *(PYTHON.rglob("*.pyi") if stubs else [])]):
        parts = path.relative_to(PYTHON).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        trees[name] = ast.parse(path.read_text(), filename=str(path))
    return trees


def test_no_function_takes_more_than_five_positional_parameters() -> None:
    too_many = []
    for module, tree in _trees().items():
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
                names = [a.arg for a in [*node.args.posonlyargs, *node.args.args]]
                if names and names[0] in ("self", "cls"):
                    names = names[1:]
                if len(names) > MAX_POSITIONAL:
                    too_many.append(
                        f"{module}:{node.lineno} {getattr(node, 'name', 'lambda')} ({len(names)})"
                    )
    assert too_many == []


def test_the_check_sees_a_function_with_six() -> None:
    tree = ast.parse("def f(a, b, c, d, e, f, *, g): ...\ndef g(self, a, b, c, d, e): ...")
    counts = [len(n.args.args) - (n.args.args[0].arg == "self") for n in tree.body]
    assert counts == [6, 5]


def test_trainer_run_reads_on_one_screen() -> None:
    tree = _trees()["dmtf.trainer"]
    trainer = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Trainer")
    run = next(n for n in trainer.body if isinstance(n, ast.FunctionDef) and n.name == "run")
    assert run.end_lineno is not None and run.end_lineno - run.lineno + 1 <= MAX_RUN_LINES


def _import_graph() -> dict[str, set[str]]:
    trees = _trees(stubs=True)
    graph: dict[str, set[str]] = {name: set() for name in trees}
    for name, tree in trees.items():
        package = (
            name if (PYTHON / name.replace(".", "/") / "__init__.py").exists() else name.rpartition(".")[0]
        )
        for node in ast.walk(tree):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*anchor, *([base] if base else [])])
                # ``from package import module`` depends on the module, ``from module import name`` on it
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in trees else base for a in node.names]
            for target in targets:
                while target and target not in trees:  # ``import a.b.c`` uses module a.b if c is not one
                    target = target.rpartition(".")[0]
                if target and target != name:
                    graph[name].add(target)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One circle through each strongly connected component of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in graph:
        if v not in index:
            visit(v)
    return found


def test_the_python_modules_import_each_other_without_a_circle() -> None:
    graph = _import_graph()
    assert "dmtf.config" in graph["dmtf.models"] and "dmtf.models" not in graph["dmtf.config"]
    assert _cycles(graph) == []


def test_the_circle_finder_finds_a_circle() -> None:
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
