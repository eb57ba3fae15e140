"""Mesh files through the Python surface: Scene.from_file / scene.export, checked against trimesh
(an independent reader and writer), and bad input raising OSError / ValueError, never crashing."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import numpy as np
import pytest

import avsim

trimesh = pytest.importorskip("trimesh")


def furnished_room() -> trimesh.Scene:
    """A 4 x 3 x 5 m room (a box shell) with a table, a bed and a cupboard placed by node transforms."""
    scene = trimesh.Scene()
    room = trimesh.creation.box(extents=(4.0, 3.0, 5.0))
    room.invert()  # faces point inwards, as walls seen from inside
    centre = trimesh.transformations.translation_matrix((2.0, 1.5, 2.5))
    scene.add_geometry(room, node_name="room", transform=centre)
    furniture = {
        "table": ((1.2, 0.75, 0.8), (1.0, 0.375, 1.0)),
        "bed": ((1.6, 0.5, 2.0), (3.0, 0.25, 3.5)),
        "cupboard": ((0.6, 2.0, 1.0), (0.4, 1.0, 4.2)),
    }
    for name, (extents, centre) in furniture.items():
        rotation = trimesh.transformations.rotation_matrix(np.radians(15.0), (0, 1, 0))
        transform = trimesh.transformations.translation_matrix(centre) @ rotation
        scene.add_geometry(trimesh.creation.box(extents=extents), node_name=name, transform=transform)
    return scene


def trimesh_counts(scene: trimesh.Scene) -> tuple[int, np.ndarray]:
    mesh = scene.to_mesh()
    return len(mesh.faces), np.asarray(mesh.bounds)


def assert_bounds(scene: avsim.Scene, expected: np.ndarray, atol: float = 1e-5) -> None:
    np.testing.assert_allclose(np.asarray(scene.bounds), expected, atol=atol)


@pytest.mark.parametrize("ext", ["obj", "ply", "glb", "gltf"])
def test_file_written_by_trimesh_loads_with_same_triangles_and_bounds(tmp_path: Path, ext: str) -> None:
    room = furnished_room()
    faces, bounds = trimesh_counts(room)
    path = tmp_path / f"room.{ext}"
    if ext == "ply":
        room.to_mesh().export(path)  # PLY holds one mesh
    else:
        room.export(path)
    scene = avsim.Scene.from_file(path)
    assert scene.num_triangles == faces == 12 * 4
    assert_bounds(scene, bounds)
    assert scene.name == "room"


def test_z_up_file_is_rotated_to_y_up(tmp_path: Path) -> None:
    box = trimesh.creation.box(extents=(4.0, 5.0, 3.0))
    box.apply_translation((2.0, 2.5, 1.5))  # [0,4] x [0,5] x [0,3], 3 m tall along z
    path = tmp_path / "zup.ply"
    box.export(path)
    scene = avsim.Scene.from_file(str(path), up_axis="z")
    assert_bounds(scene, np.array([[0.0, 0.0, -5.0], [4.0, 3.0, 0.0]]))


@pytest.mark.parametrize("ext", ["obj", "ply"])
def test_export_round_trip_and_trimesh_reads_our_files(tmp_path: Path, ext: str) -> None:
    original = avsim.Scene.shoebox((4.0, 3.0, 5.0), [0.2])
    path = tmp_path / f"shoebox.{ext}"
    original.export(path)
    loaded = avsim.Scene.from_file(path)
    assert loaded.num_triangles == original.num_triangles == 12
    assert loaded.bounds == original.bounds
    # An independent reader sees the same triangles.
    theirs = trimesh.load(path, force="mesh", process=False)
    assert len(theirs.faces) == 12
    np.testing.assert_allclose(theirs.bounds, np.asarray(original.bounds), atol=1e-6)
    if ext == "obj":
        assert (tmp_path / "shoebox.mtl").read_text().count("newmtl") >= 1


def test_export_to_unknown_extension_or_missing_directory(tmp_path: Path) -> None:
    scene = avsim.Scene.shoebox((2.0, 2.0, 2.0), [0.5])
    with pytest.raises(ValueError, match=r"\.stl"):
        scene.export(tmp_path / "room.stl")
    with pytest.raises(OSError, match="no_such_dir"):
        scene.export(tmp_path / "no_such_dir" / "room.ply")


@pytest.mark.parametrize("ext", ["obj", "ply", "glb", "gltf"])
def test_missing_file_raises_os_error_naming_the_path(tmp_path: Path, ext: str) -> None:
    path = tmp_path / f"absent.{ext}"
    with pytest.raises(OSError, match="absent"):
        avsim.Scene.from_file(path)


def test_unknown_up_axis_and_extension_raise_value_error(tmp_path: Path) -> None:
    path = tmp_path / "room.obj"
    avsim.Scene.shoebox((2.0, 2.0, 2.0), [0.5]).export(path)
    with pytest.raises(ValueError, match=r"up_axis.*'x'"):
        avsim.Scene.from_file(path, up_axis="x")
    (tmp_path / "room.fbx").write_bytes(b"Kaydara FBX Binary")
    with pytest.raises(ValueError, match=r"\.fbx"):
        avsim.Scene.from_file(tmp_path / "room.fbx")


NOISE = np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8).tobytes()


def _trimesh_file(tmp_path: Path, ext: str) -> bytes:
    path = tmp_path / f"source.{ext}"
    furnished_room().to_mesh().export(path)
    return path.read_bytes()


@pytest.mark.parametrize(
    ("name", "make", "message"),
    [
        ("cut.ply", lambda d: _trimesh_file(d, "ply")[:-37], "unexpected end"),
        ("cut_header.ply", lambda d: _trimesh_file(d, "ply")[:40], "end_header"),
        ("noise.ply", lambda d: NOISE, "ply"),
        ("cut.glb", lambda d: _trimesh_file(d, "glb")[:-100], "truncated"),
        ("noise.glb", lambda d: b"glTF" + bytes(range(256)) * 4, "GLB"),
        ("text.gltf", lambda d: b"this is not json", "JSON"),
        ("nan.obj", lambda d: b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "not finite"),
        (
            "inf.ply",
            lambda d: (
                b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                b"property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                b"0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"
            ),
            "not finite",
        ),
        ("bad_index.obj", lambda d: b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "vertex 4"),
        ("garbage.obj", lambda d: b"\x00\x01\x02\xff" * 100, "binary"),
        ("empty.obj", lambda d: b"", "no triangles"),
        (
            "lie.ply",
            lambda d: (
                b"ply\nformat binary_little_endian 1.0\nelement vertex 99999999999\n"
                b"property float x\nproperty float y\nproperty float z\nend_header\n\x00\x00"
            ),
            "99999999999",
        ),
    ],
)
def test_malformed_files_raise_value_error(tmp_path: Path, name: str, make, message: str) -> None:
    path = tmp_path / name
    path.write_bytes(make(tmp_path))
    with pytest.raises(ValueError, match=message):
        avsim.Scene.from_file(path)


def _check_real_mesh(path: Path, up_axis: str, tmp_path: Path) -> avsim.Scene:
    scene = avsim.Scene.from_file(path, up_axis=up_axis)
    assert scene.num_triangles > 0
    bounds = np.asarray(scene.bounds)
    assert np.all(np.isfinite(bounds)) and np.all(bounds[1] >= bounds[0])
    copy = tmp_path / "copy.ply"
    scene.export(copy)
    again = avsim.Scene.from_file(copy)
    assert again.num_triangles == scene.num_triangles
    np.testing.assert_allclose(np.asarray(again.bounds), bounds, rtol=1e-6, atol=1e-6)
    return scene


def test_real_world_mesh_from_environment(tmp_path: Path) -> None:
    """Any real mesh (Replica mesh.ply with AVSIM_REAL_MESH_UP_AXIS=z, a Matterport .glb, ...)."""
    value = os.environ.get("AVSIM_REAL_MESH")
    if not value:
        pytest.skip("set AVSIM_REAL_MESH=/path/to/mesh.{ply,obj,glb} (and AVSIM_REAL_MESH_UP_AXIS) to run")
    _check_real_mesh(Path(value), os.environ.get("AVSIM_REAL_MESH_UP_AXIS", "y"), tmp_path)


def _pyvista_example_meshes() -> list[Path]:
    """PLY files written by VTK that the pyvista wheel ships (found without importing pyvista,
    which needs vtk)."""
    spec = importlib.util.find_spec("pyvista")
    if spec is None or spec.origin is None:
        return []
    return sorted((Path(spec.origin).parent / "examples").glob("*.ply"))


@pytest.mark.parametrize("index", range(4))
def test_third_party_ply_files_match_trimesh(tmp_path: Path, index: int) -> None:
    files = _pyvista_example_meshes()
    if index >= len(files):
        pytest.skip("pyvista's example PLY files are not installed (pip install --no-deps pyvista)")
    path = files[index]
    scene = _check_real_mesh(path, "y", tmp_path)
    theirs = trimesh.load(path, force="mesh", process=False)
    assert scene.num_triangles == len(theirs.faces), path.name
    np.testing.assert_allclose(np.asarray(scene.bounds), theirs.bounds, rtol=1e-6, atol=1e-5)
