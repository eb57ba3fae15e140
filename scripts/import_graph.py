#!/usr/bin/env python3
"""The file-level import graph of the Rust crate and of `python/`, its circles, and oversize files.

    python scripts/import_graph.py                 # everything; exits 1 on any circle or oversize file
    python scripts/import_graph.py --part rust     # only crates/avsim/src (also: python, sizes)
    python scripts/import_graph.py --quiet         # only the findings, not the whole graph

Rust (`crates/avsim/src`): modules are resolved to files from the `mod` declarations, starting at
`lib.rs`. An edge A → B is drawn when A names an item of B: through `use crate::…`, `use super::…`,
`use self::…`, a `use` of a child module, or the same paths written inline in code (`crate::x::f()`,
`child::f()`). A name that a file re-exports (`pub use other::Name`) is followed to the file that
defines it, so a facade `mod.rs` is not a circle with the files it re-exports. `mod` declarations
alone are structure, not edges. Comments and string literals are ignored.

Python (`python/avsim`, `python/dmtf`): `import` and `from … import` between their modules,
including imports inside functions (a lazy import still ties the two files together); a name
imported from a package is followed through the package's own re-exports to the file defining it.

A circle is a strongly connected component of more than one file. The size check fails every file
of `crates/avsim/src` over `MAX_LINES` lines that `ALLOWED_OVERSIZE` does not name with its reason
(`docs/ARCHITECTURE.md`, "Modules"). Standard library only.
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RUST_SRC = ROOT / "crates" / "avsim" / "src"
PYTHON_SRC = ROOT / "python"
PYTHON_PACKAGES = ("avsim", "dmtf")

MAX_LINES = 400
# Files allowed over MAX_LINES, each with why it is one file. Paths relative to crates/avsim/src.
ALLOWED_OVERSIZE: dict[str, str] = {}

# An edge: (from file, to file) -> the first line of `from file` that makes it.
Edges = dict[tuple[Path, Path], int]


# ---------------------------------------------------------------------------------------------
# Rust
# ---------------------------------------------------------------------------------------------


def strip_rust(text: str) -> str:
    """The source with comments and string / char literals blanked, line breaks kept."""
    out: list[str] = []
    i, n = 0, len(text)

    def blank(segment: str) -> str:
        return "".join("\n" if c == "\n" else " " for c in segment)

    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(blank(text[i:j]))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(blank(text[i:j]))
            i = j
        elif (m := re.match(r'b?r(#*)"', text[i:])) and (i == 0 or not _ident_char(text[i - 1])):
            end = '"' + m.group(1)
            j = text.find(end, i + m.end())
            j = n if j < 0 else j + len(end)
            out.append('""' + blank(text[i + 2 : j]))
            i = j
        elif c == '"' or (c == "b" and text.startswith('b"', i) and (i == 0 or not _ident_char(text[i - 1]))):
            j = i + (2 if c == "b" else 1)
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append('""' + blank(text[i + 2 : j]))
            i = j
        elif c == "'":
            # A char literal ('x', '\n', '\u{1F600}') or a lifetime ('a): only the former is skipped.
            if text.startswith("\\", i + 1):
                j = i + 2
                while j < n and text[j] != "'":
                    j += 2 if text[j] == "\\" else 1
                out.append(blank(text[i : j + 1]))
                i = j + 1
            elif i + 2 < n and text[i + 2] == "'":
                out.append("   ")
                i += 3
            else:
                out.append(c)
                i += 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _ident_char(c: str) -> bool:
    return c.isalnum() or c == "_"


def split_use_tree(tree: str) -> list[tuple[list[str], str | None]]:
    """`a::{b, c::{d as e, *}}` → [(['a', 'b'], 'b'), (['a', 'c', 'd'], 'e'), (['a', 'c', '*'], None)]."""
    tree = re.sub(r"\s+", " ", tree).strip()
    results: list[tuple[list[str], str | None]] = []

    def parse(prefix: list[str], s: str) -> None:
        s = s.strip()
        if not s:
            return
        if s.startswith("::"):
            s = s[2:]
        brace = s.find("{")
        if brace >= 0:
            head = [p.strip() for p in s[:brace].split("::") if p.strip()]
            inner = s[brace + 1 : s.rfind("}")]
            for part in _split_top_level(inner):
                parse(prefix + head, part)
            return
        alias = None
        if " as " in s:
            s, alias = (x.strip() for x in s.split(" as ", 1))
        parts = [p.strip() for p in s.split("::") if p.strip()]
        if parts and parts[-1] == "self":
            parts = parts[:-1]
            name = alias or (parts[-1] if parts else None)
        else:
            name = alias or (parts[-1] if parts and parts[-1] != "*" else None)
        results.append((prefix + parts, name))

    parse([], tree)
    return results


def _split_top_level(s: str) -> list[str]:
    parts, depth, start = [], 0, 0
    for i, c in enumerate(s):
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
        elif c == "," and depth == 0:
            parts.append(s[start:i])
            start = i + 1
    parts.append(s[start:])
    return parts


class RustCrate:
    """The crate's modules (file and inline), their files, uses and re-exports."""

    def __init__(self, src: Path) -> None:
        self.src = src
        # Module path (tuple of names from the crate root) -> the file that holds it.
        self.module_file: dict[tuple[str, ...], Path] = {}
        # File -> its module path (the file's own module, not its inline ones).
        self.file_module: dict[Path, tuple[str, ...]] = {}
        # Module path -> {re-exported name: absolute path it names}.
        self.reexports: dict[tuple[str, ...], dict[str, list[str]]] = defaultdict(dict)
        # (file, line, module path where written, path segments) for every reference found.
        self.references: list[tuple[Path, int, tuple[str, ...], list[str]]] = []
        self.unresolved: list[str] = []
        self._load(src / "lib.rs", ())

    def _load(self, path: Path, module: tuple[str, ...]) -> None:
        if not path.exists():
            self.unresolved.append(f"module {'::'.join(module)}: no file {path}")
            return
        self.module_file[module] = path
        self.file_module[path] = module
        code = strip_rust(path.read_text(encoding="utf-8"))
        line_of = _line_index(code)
        # Inline modules: a stack of (brace depth at which it closes, module path).
        stack: list[tuple[int, tuple[str, ...], int]] = []
        spans: list[tuple[int, int, tuple[str, ...]]] = []
        depth = 0
        use_spans: list[tuple[int, int]] = []
        children: dict[tuple[str, ...], set[str]] = defaultdict(set)
        token = re.compile(
            r"(?P<mod>\bmod\s+(?P<name>\w+)\s*(?P<end>[;{]))"
            r"|(?P<use>\b(?P<pub>pub(?:\s*\([^)]*\))?\s+)?use\s+(?P<tree>[^;]+);)"
            r"|(?P<open>\{)|(?P<close>\})"
        )
        for m in token.finditer(code):
            current = stack[-1][1] if stack else module
            if m.group("mod"):
                name = m.group("name")
                children[current].add(name)
                if m.group("end") == "{":
                    depth += 1
                    stack.append((depth, (*current, name), m.start()))
                    self.module_file[(*current, name)] = path
                else:
                    self._load(self._child_file(path, module, current, name), (*current, name))
            elif m.group("use"):
                use_spans.append((m.start(), m.end()))
                for segments, alias in split_use_tree(m.group("tree")):
                    self.references.append((path, line_of(m.start()), current, segments))
                    if m.group("pub") and alias:
                        self.reexports[current][alias] = self._absolute(current, segments) or []
            elif m.group("open"):
                depth += 1
            elif m.group("close"):
                if stack and stack[-1][0] == depth:
                    _, inner, start = stack.pop()
                    spans.append((start, m.end(), inner))
                depth -= 1
        # Paths written inline: crate::…, super::…, self::…, or a child module's name.
        inline = re.compile(r"(?<![\w:])(?P<path>\w+(?:\s*::\s*\w+)+)")
        for m in inline.finditer(code):
            if any(a <= m.start() < b for a, b in use_spans):
                continue
            segments = [s.strip() for s in m.group("path").split("::")]
            # The innermost inline module around the path is where it is written.
            owner = min(
                ((b - a, inner) for a, b, inner in spans if a <= m.start() < b),
                key=lambda t: t[0],
                default=(0, module),
            )[1]
            if segments[0] in ("crate", "super", "self") or segments[0] in children.get(owner, ()):
                self.references.append((path, line_of(m.start()), owner, segments))

    def _child_file(self, path: Path, module: tuple[str, ...], current: tuple[str, ...], name: str) -> Path:
        # A file `a.rs` or `a/mod.rs` holds module a; its children live in `a/`.
        if path.name in ("lib.rs", "mod.rs"):
            base = path.parent
        else:
            base = path.parent / path.stem
        for inner in current[len(module) :]:
            base = base / inner
        candidate = base / f"{name}.rs"
        return candidate if candidate.exists() else base / name / "mod.rs"

    def _absolute(self, current: tuple[str, ...], segments: list[str]) -> list[str] | None:
        """The path from the crate root, or None for another crate (std, rayon, …)."""
        if not segments:
            return None
        base: list[str] = list(current)
        rest = list(segments)
        if rest[0] == "crate":
            base, rest = [], rest[1:]
        elif rest[0] in ("super", "self"):
            while rest and rest[0] in ("super", "self"):
                if rest[0] == "super":
                    base = base[:-1]
                rest = rest[1:]
        elif (*current, rest[0]) not in self.module_file:
            return None
        return base + rest

    def resolve(self, absolute: list[str], seen: frozenset[tuple[str, ...]] = frozenset()) -> Path | None:
        """The file defining what `absolute` names: its longest module prefix, through re-exports."""
        for cut in range(len(absolute), -1, -1):
            module = tuple(absolute[:cut])
            if module in self.module_file:
                rest = absolute[cut:]
                if rest and rest[0] in self.reexports.get(module, {}) and module not in seen:
                    target = self.reexports[module][rest[0]]
                    if target:
                        found = self.resolve(target + rest[1:], seen | {module})
                        if found is not None:
                            return found
                return self.module_file[module]
        return None

    def edges(self) -> Edges:
        edges: Edges = {}
        for path, line, current, segments in self.references:
            absolute = self._absolute(current, segments)
            if absolute is None:
                continue
            target = self.resolve(absolute)
            if target is not None and target != path:
                edges.setdefault((path, target), line)
        return edges


def _line_index(text: str):
    starts = [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]

    def line_of(offset: int) -> int:
        lo, hi = 0, len(starts)
        while lo + 1 < hi:
            mid = (lo + hi) // 2
            if starts[mid] <= offset:
                lo = mid
            else:
                hi = mid
        return lo + 1

    return line_of


# ---------------------------------------------------------------------------------------------
# Python
# ---------------------------------------------------------------------------------------------


def python_modules(src: Path) -> dict[str, Path]:
    modules: dict[str, Path] = {}
    for package in PYTHON_PACKAGES:
        # A compiled module (`_native`) is known by its stub.
        stubs = [p for p in (src / package).rglob("*.pyi") if not p.with_suffix(".py").exists()]
        for path in sorted([*(src / package).rglob("*.py"), *stubs]):
            parts = list(path.relative_to(src).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            modules[".".join(parts)] = path
    return modules


def python_edges(src: Path) -> Edges:
    modules = python_modules(src)
    packages = {name for name, path in modules.items() if path.name == "__init__.py"}
    trees = {name: ast.parse(path.read_text(encoding="utf-8"), str(path)) for name, path in modules.items()}

    def base_of(name: str, node: ast.ImportFrom) -> str:
        if not node.level:
            return node.module or ""
        package = name if name in packages else name.rpartition(".")[0]
        for _ in range(node.level - 1):
            package = package.rpartition(".")[0]
        return f"{package}.{node.module}" if node.module else package

    # Package -> {name it imports: the module that name comes from}, to follow re-exports.
    reexports: dict[str, dict[str, str]] = defaultdict(dict)
    for name in packages:
        for node in trees[name].body:
            if isinstance(node, ast.ImportFrom):
                base = base_of(name, node)
                for alias in node.names:
                    reexports[name][alias.asname or alias.name] = (
                        f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base
                    )

    def resolve(target: str, name: str | None, seen: frozenset[str] = frozenset()) -> str | None:
        if name is not None and f"{target}.{name}" in modules:
            return f"{target}.{name}"
        while target and target not in modules:
            target = target.rpartition(".")[0]
        if not target:
            return None
        if name is not None and name in reexports.get(target, {}) and target not in seen:
            source = reexports[target][name]
            if source != target:
                return resolve(source, name, seen | {target}) or source
        return target

    edges: Edges = {}
    for name, tree in trees.items():
        for node in ast.walk(tree):
            found: list[str | None] = []
            if isinstance(node, ast.Import):
                found = [resolve(alias.name, None) for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = base_of(name, node)
                found = [resolve(base, alias.name) for alias in node.names]
            for target in found:
                if target is not None and target != name:
                    edges.setdefault((modules[name], modules[target]), node.lineno)
    return edges


# ---------------------------------------------------------------------------------------------
# Circles and sizes
# ---------------------------------------------------------------------------------------------


def circles(edges: Edges) -> list[list[Path]]:
    """Strongly connected components of more than one file (Tarjan's algorithm)."""
    graph: dict[Path, list[Path]] = defaultdict(list)
    for a, b in sorted(edges):
        graph[a].append(b)
        graph.setdefault(b, [])
    index: dict[Path, int] = {}
    low: dict[Path, int] = {}
    stack: list[Path] = []
    on_stack: set[Path] = set()
    found: list[list[Path]] = []

    def visit(v: Path) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    sys.setrecursionlimit(10_000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


def oversize(src: Path) -> list[str]:
    problems = []
    for path in sorted(src.rglob("*.rs")):
        rel = path.relative_to(src).as_posix()
        lines = len(path.read_text(encoding="utf-8").splitlines())
        if lines > MAX_LINES and rel not in ALLOWED_OVERSIZE:
            problems.append(f"{rel}: {lines} lines (over {MAX_LINES}, not in ALLOWED_OVERSIZE)")
    return problems


def report(title: str, edges: Edges, quiet: bool) -> int:
    def rel(p: Path) -> str:
        return p.relative_to(ROOT).as_posix()

    if not quiet:
        print(f"## {title}: {len(edges)} edges")
        by_file: dict[Path, list[Path]] = defaultdict(list)
        for a, b in sorted(edges):
            by_file[a].append(b)
        for a, targets in sorted(by_file.items()):
            print(f"{rel(a)} -> {', '.join(rel(b) for b in targets)}")
    found = circles(edges)
    for component in found:
        members = set(component)
        inside = sorted((a, b) for a, b in edges if a in members and b in members)
        print(f"CIRCLE ({title}) between {len(component)} files:")
        for a, b in inside:
            print(f"    {rel(a)}:{edges[(a, b)]} -> {rel(b)}")
    if not found:
        print(f"{title}: no circle between files")
    return len(found)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--part", choices=("rust", "python", "sizes"), action="append")
    parser.add_argument("--quiet", action="store_true", help="print only circles and oversize files")
    args = parser.parse_args()
    parts = args.part or ["rust", "python", "sizes"]
    failures = 0
    if "rust" in parts:
        crate = RustCrate(RUST_SRC)
        for problem in crate.unresolved:
            print(f"UNRESOLVED: {problem}")
            failures += 1
        failures += report("rust crates/avsim/src", crate.edges(), args.quiet)
    if "python" in parts:
        failures += report("python/", python_edges(PYTHON_SRC), args.quiet)
    if "sizes" in parts:
        for problem in oversize(RUST_SRC):
            print(f"OVERSIZE: {problem}")
            failures += 1
        for rel, reason in ALLOWED_OVERSIZE.items():
            print(f"allowed over {MAX_LINES} lines: {rel} ({reason})")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
