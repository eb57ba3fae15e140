"""Python surface of procedural scenes and the navigation graph (docs/ARCHITECTURE.md, "The Python
layer"), and the viz command."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import avsim
from viz_cli import run_viz


@pytest.fixture(scope="module")
def replica() -> avsim.Scene:
    return avsim.Scene.procedural(0, preset="replica")


@pytest.fixture(scope="module")
def graph(replica: avsim.Scene) -> avsim.NavGraph:
    return replica.nav_graph()


def test_procedural_scene_has_rooms_and_triangles(replica: avsim.Scene) -> None:
    assert replica.name == "replica-0"
    assert replica.num_triangles > 12
    rooms = replica.rooms
    assert 1 <= len(rooms) <= 6
    area = sum((r["max_xz"][0] - r["min_xz"][0]) * (r["max_xz"][1] - r["min_xz"][1]) for r in rooms)
    assert 10.0 <= area <= 150.0
    vertices, faces, materials = replica.triangles()
    assert vertices.dtype == np.float32 and vertices.shape[1] == 3
    assert faces.dtype == np.int64 and faces.shape == (replica.num_triangles, 3)
    assert materials.shape == (replica.num_triangles,)
    assert faces.max() < len(vertices) and materials.max() < len(replica.material_names)


def test_same_seed_same_mesh_different_seed_differs() -> None:
    a = avsim.Scene.procedural(5, "mp3d").triangles()
    b = avsim.Scene.procedural(5, "mp3d").triangles()
    c = avsim.Scene.procedural(6, "mp3d").triangles()
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert a[0].shape != c[0].shape or not np.array_equal(a[0], c[0])


def test_nav_graph_shapes_and_dtypes(graph: avsim.NavGraph) -> None:
    n = graph.num_nodes
    assert n > 0 and len(graph) == n
    assert graph.spacing == 0.5
    assert graph.positions.shape == (n, 3) and graph.positions.dtype == np.float32
    edges = graph.edges
    assert edges.ndim == 2 and edges.shape[1] == 2 and edges.dtype == np.int64
    assert (edges[:, 0] < edges[:, 1]).all() and edges.max() < n
    # Edges join lattice neighbours one spacing apart.
    lengths = np.linalg.norm(graph.positions[edges[:, 0]] - graph.positions[edges[:, 1]], axis=1)
    np.testing.assert_allclose(lengths, 0.5, atol=1e-4)


def test_geodesic_distances_match_a_python_bfs(graph: avsim.NavGraph) -> None:
    n = graph.num_nodes
    adjacency: list[list[int]] = [[] for _ in range(n)]
    for a, b in graph.edges:
        adjacency[a].append(int(b))
        adjacency[b].append(int(a))
    goal = n // 2
    hops = np.full(n, np.inf)
    hops[goal] = 0
    frontier = [goal]
    while frontier:
        nxt = []
        for v in frontier:
            for w in adjacency[v]:
                if np.isinf(hops[w]):
                    hops[w] = hops[v] + 1
                    nxt.append(w)
        frontier = nxt
    d = graph.geodesic_distances(goal)
    assert d.shape == (n,) and d.dtype == np.float32
    np.testing.assert_allclose(d, hops * 0.5)


def test_oracle_and_neighbors(graph: avsim.NavGraph) -> None:
    n = graph.num_nodes
    node = 0
    assert graph.oracle_action_count(node, 0, node) == 1  # already there: STOP
    for heading in range(4):
        nb = graph.neighbor(node, heading)
        if nb is not None:
            # One forward + STOP when facing the neighbour; facing away costs two turns more.
            assert graph.oracle_action_count(node, heading, nb) == 2
            assert graph.oracle_action_count(node, (heading + 2) % 4, nb) == 4
    assert graph.oracle_action_count(0, 0, n - 1) >= graph.geodesic_distances(n - 1)[0] / 0.5 + 1


def test_shoebox_nav_graph_counts_nodes() -> None:
    g = avsim.Scene.shoebox((4.0, 3.0, 5.0), [0.2]).nav_graph()
    assert g.num_nodes == 7 * 9
    assert avsim.Scene.shoebox((4.0, 3.0, 5.0), [0.2]).nav_graph(1.0).num_nodes == 3 * 4


@pytest.mark.parametrize("spacing", [0.0, -1.0, float("nan")])
def test_bad_spacing_raises_value_error_naming_it(replica: avsim.Scene, spacing: float) -> None:
    with pytest.raises(ValueError, match="spacing"):
        replica.nav_graph(spacing)


def test_bad_preset_and_nodes_raise_value_error(graph: avsim.NavGraph) -> None:
    with pytest.raises(ValueError, match=r"preset.*'castle'"):
        avsim.Scene.procedural(0, "castle")
    with pytest.raises(ValueError, match=f"goal_node = {graph.num_nodes}"):
        graph.geodesic_distances(graph.num_nodes)
    with pytest.raises(ValueError, match="goal_node = -1"):
        graph.geodesic_distances(-1)
    with pytest.raises(ValueError, match="heading"):
        graph.neighbor(0, 4)
    with pytest.raises(ValueError, match="node"):
        graph.oracle_action_count(10**9, 0, 0)


def test_no_walkable_floor_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="no walkable floor"):
        avsim.Scene.shoebox((4.0, 1.0, 4.0), [0.2]).nav_graph()


def test_viz_scene_writes_a_png(tmp_path: Path) -> None:
    result = run_viz("scene", "--seed", "0", "--preset", "replica", "--out", str(tmp_path))
    pngs = sorted(tmp_path.glob("*.png"))
    assert pngs, result.stdout
    from PIL import Image

    for p in pngs:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        pixels = np.asarray(Image.open(p).convert("L"), dtype=np.float32)
        assert pixels.std() > 5, f"{p.name} is nearly uniform"
    assert any(p.name.endswith("_map.png") for p in pngs)
    assert any(p.name.endswith("_depth.png") for p in pngs), "the renderer is built, so views are written"
    for p in (p for p in pngs if p.name.endswith("_depth.png")):  # a colour map with its scale, not grey
        rgb = np.asarray(Image.open(p).convert("RGB"), dtype=np.float32)
        assert np.abs(rgb[..., 0] - rgb[..., 2]).mean() > 10, f"{p.name} has no colour map"


def test_viz_rejects_unknown_subcommand() -> None:
    result = subprocess.run([sys.executable, "-m", "avsim.viz", "nope"], capture_output=True, text=True)
    assert result.returncode == 2 and "unknown subcommand" in result.stderr
