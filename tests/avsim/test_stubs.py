"""The hand-written stubs ``python/avsim/_native.pyi`` describe exactly what the native module exports."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

from avsim import _native

STUBS = Path(__file__).resolve().parents[2] / "python" / "avsim" / "_native.pyi"


def _stubbed() -> dict[str, set[str]]:
    """Top-level stub names → their member names (empty for functions and constants)."""
    tree = ast.parse(STUBS.read_text())
    names: dict[str, set[str]] = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names[node.name] = {
                m.name for m in node.body if isinstance(m, (ast.FunctionDef, ast.AsyncFunctionDef))
            }
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            names[node.name] = set()
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = set()
    return names


def test_every_public_native_name_has_a_stub_and_every_stub_exists() -> None:
    stubbed = _stubbed()
    public = set(_native.__all__)
    assert public - set(stubbed) == set(), "exported but not stubbed"
    stubbed_public = {n for n in stubbed if not n.startswith("_")}
    assert stubbed_public - public - {"__version__"} == set(), "stubbed, not exported"


def test_class_stubs_list_the_real_methods() -> None:
    for name, members in _stubbed().items():
        native = getattr(_native, name, None)
        if not inspect.isclass(native):
            continue
        real = {m for m in dir(native) if not m.startswith("_")}
        stub_public = {m for m in members if not m.startswith("_")}
        assert stub_public <= real, f"{name}: stubs name missing members {stub_public - real}"
        assert real - stub_public == set(), f"{name}: members without stubs {real - stub_public}"
