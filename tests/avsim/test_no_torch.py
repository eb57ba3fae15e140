"""This folder runs without torch (docs/ARCHITECTURE.md "Tests"): no module in it, nor a helper it
imports from tests/helpers/, imports the learner or a torch library, even inside a function."""

from __future__ import annotations

import ast
from pathlib import Path

HERE = Path(__file__).resolve().parent
HELPERS = HERE.parent / "helpers"
TORCH_WORLD = {"torch", "torchrl", "tensordict", "stable_baselines3", "dmtf", "dmtf_fakes"}


def _imports(path: Path) -> set[str]:
    """Top-level names of every module ``path`` imports (``import``, ``from``, ``importorskip``)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module.split(".")[0])
        elif isinstance(node, ast.Call) and getattr(node.func, "attr", None) == "importorskip":
            if node.args and isinstance(node.args[0], ast.Constant):
                names.add(str(node.args[0].value).split(".")[0])
    return names


def test_nothing_here_imports_torch_or_the_learner() -> None:
    files = sorted(HERE.glob("*.py"))
    assert len(files) > 10
    offenders = {}
    for path in files:
        helpers = [HELPERS / f"{name}.py" for name in _imports(path) if (HELPERS / f"{name}.py").is_file()]
        for source in [path, *helpers]:
            if bad := _imports(source) & TORCH_WORLD:
                offenders[f"{path.name} via {source.name}" if source != path else path.name] = sorted(bad)
    assert not offenders, offenders
