"""The import graph has no circle between files, and no file of the Rust crate outgrows its screen
(`scripts/import_graph.py`; `docs/ARCHITECTURE.md`, "Layers")."""

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "import_graph.py"


def _load_script():
    spec = importlib.util.spec_from_file_location("import_graph", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


graph = _load_script()


@pytest.mark.parametrize("part", ["rust", "python", "sizes"])
def test_the_repository_passes(part: str) -> None:
    done = subprocess.run(
        [sys.executable, str(SCRIPT), "--part", part, "--quiet"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stdout + done.stderr


def _write(root: Path, files: dict[str, str]) -> None:
    for name, text in files.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def _names(root: Path, edges) -> set[tuple[str, str]]:
    return {(a.relative_to(root).as_posix(), b.relative_to(root).as_posix()) for a, b in edges}


def _circles(root: Path, edges) -> list[list[str]]:
    return [[p.relative_to(root).as_posix() for p in circle] for circle in graph.circles(edges)]


def test_a_rust_circle_is_found_through_use_paths_and_inline_paths(tmp_path: Path) -> None:
    _write(
        tmp_path,
        {
            "lib.rs": "pub mod geo;\npub mod task;\n",
            # A facade: re-exports are followed to the defining file, so this is not a circle.
            "geo/mod.rs": "mod shape;\nmod io;\npub use shape::Shape;\npub use io::load;\n",
            "geo/shape.rs": "pub struct Shape;\n// use super::io::load; (a comment is no edge)\n",
            "geo/io.rs": 'use super::Shape;\npub fn load() -> Shape { let _ = "crate::task::run"; Shape }\n',
            "task.rs": "pub fn run() { crate::geo::load(); }\n#[cfg(test)]\nmod tests { use super::run; }\n",
        },
    )
    crate = graph.RustCrate(tmp_path)
    assert not crate.unresolved
    edges = crate.edges()
    assert _names(tmp_path, edges) == {
        ("geo/mod.rs", "geo/shape.rs"),
        ("geo/mod.rs", "geo/io.rs"),
        ("geo/io.rs", "geo/shape.rs"),
        ("task.rs", "geo/io.rs"),
    }
    assert graph.circles(edges) == []

    # The shape now calls back into the loader that uses it: a circle of two files.
    (tmp_path / "geo/shape.rs").write_text("pub struct Shape;\npub fn again() { super::io::load(); }\n")
    assert _circles(tmp_path, graph.RustCrate(tmp_path).edges()) == [["geo/io.rs", "geo/shape.rs"]]


def test_a_python_circle_is_found_through_lazy_and_relative_imports(tmp_path: Path) -> None:
    _write(
        tmp_path,
        {
            "avsim/__init__.py": "from avsim.env import Env\n",
            "avsim/env.py": "from . import spaces\nclass Env: ...\n",
            "avsim/spaces.py": "X = 1\n",
            "dmtf/__init__.py": "",
            "dmtf/config.py": "def variants():\n    from dmtf.models import VARIANTS\n    return VARIANTS\n",
            "dmtf/models.py": "import avsim\nVARIANTS = {}\n",
        },
    )
    edges = graph.python_edges(tmp_path)
    assert _names(tmp_path, edges) == {
        ("avsim/__init__.py", "avsim/env.py"),
        ("avsim/env.py", "avsim/spaces.py"),
        ("dmtf/config.py", "dmtf/models.py"),
        ("dmtf/models.py", "avsim/__init__.py"),
    }
    assert graph.circles(edges) == []
    (tmp_path / "dmtf/models.py").write_text("from .config import variants\nVARIANTS = {}\n")
    assert _circles(tmp_path, graph.python_edges(tmp_path)) == [["dmtf/config.py", "dmtf/models.py"]]


def test_oversize_files_fail_unless_allowed_with_a_reason(tmp_path: Path, monkeypatch) -> None:
    _write(tmp_path, {"lib.rs": "\n" * (graph.MAX_LINES + 1), "small.rs": "\n"})
    assert [p.split(":")[0] for p in graph.oversize(tmp_path)] == ["lib.rs"]
    monkeypatch.setitem(graph.ALLOWED_OVERSIZE, "lib.rs", "a table generated from a spec")
    assert graph.oversize(tmp_path) == []
    assert all(reason.strip() for reason in graph.ALLOWED_OVERSIZE.values())
