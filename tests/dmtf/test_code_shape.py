"""Shape rules of the Python code, read from its syntax trees (docs/ARCHITECTURE.md, "The learner"):
no function takes more than five positional parameters and ``Trainer.run`` fits on a screen."""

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


# The import graph of python/ (no circle) is checked with the crate's by scripts/import_graph.py
# (tests/avsim/test_import_graph.py): one checker for both.
