"""A tiny SoundSpaces 1.0 data folder, in exactly the layout `facebookresearch/sound-spaces` reads
(`soundspaces/utils.py::load_metadata`, `SoundSpacesSim._compute_audiogoal`, `AudioNavDataset`),
and the references the tests compare avsim with: SoundSpaces' step rule and audio, re-implemented
here from its code, not from avsim's.

Scene ``room_0``: a 3×3 grid of points one grid step apart (0.5 m Replica, 1.0 m MP3D), ids
``r·3 + c`` at habitat ``(step·c, 0, −step·r)``, with point 4 (the centre) left out of the graph; a
box room around it (``mesh_semantic.ply`` for Replica, ``room_0.glb`` for MP3D, both z up).
"""

from __future__ import annotations

import gzip
import importlib.util
import json
import math
import pickle
import sys
import types
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.io import wavfile
from scipy.signal import fftconvolve

SCENE = "room_0"


@dataclass(frozen=True)
class Dataset:
    name: str
    sample_rate: int
    points_height: float  # load_metadata's offset
    grid: float

    def mesh_path(self, root: Path) -> Path:
        scenes = root / "scene_datasets" / self.name
        return scenes / SCENE / ("habitat/mesh_semantic.ply" if self.name == "replica" else f"{SCENE}.glb")

    def scene_id(self) -> str:
        return f"{self.name}/{SCENE}/" + (
            "habitat/mesh_semantic.ply" if self.name == "replica" else f"{SCENE}.glb"
        )


REPLICA = Dataset("replica", 44_100, 1.5528907, 0.5)
MP3D = Dataset("mp3d", 16_000, 1.5, 1.0)
DATASET = REPLICA.name
SAMPLE_RATE = REPLICA.sample_rate
IDS = [0, 1, 2, 3, 5, 6, 7, 8]  # graph nodes; point 4 is in points.txt only
SOURCES = [0, 8]
MISSING_RIRS = {(2, 0, 90), (7, 8, 0)}  # (receiver, source, azimuth) files left out: silence


def habitat_point(node: int, dataset: Dataset = REPLICA) -> tuple[float, float, float]:
    r, c = divmod(node, 3)
    return (dataset.grid * c, 0.0, -dataset.grid * r)


def mesh_point(node: int, dataset: Dataset = REPLICA) -> tuple[float, float, float]:
    """The points.txt row: habitat (x, y, z) = mesh (x, z − height, −y)."""
    x, y, z = habitat_point(node, dataset)
    return (x, -z, y + dataset.points_height)


@dataclass
class Fixture:
    root: Path
    sound: np.ndarray
    dataset: Dataset = REPLICA
    rirs: dict[tuple[int, int, int], np.ndarray] = field(default_factory=dict)
    episodes: list[dict] = field(default_factory=list)


def _edges() -> list[tuple[int, int]]:
    edges = []
    for a in IDS:
        for b in IDS:
            (ra, ca), (rb, cb) = divmod(a, 3), divmod(b, 3)
            if a < b and abs(ra - rb) + abs(ca - cb) == 1:
                edges.append((a, b))
    return edges


def _write_graph(path: Path, with_networkx: bool, dataset: Dataset) -> None:
    points = {n: tuple(np.float64(v) for v in habitat_point(n, dataset)) for n in IDS}
    if with_networkx:
        import networkx as nx

        g = nx.Graph()
        for n in IDS:
            g.add_node(n, point=points[n])
        g.add_edges_from(_edges())
        path.write_bytes(pickle.dumps(g))
        return
    # Without networkx: an object that pickles exactly as a networkx Graph does (same class path,
    # same __dict__ layout), written with the pickle module alone.
    module = types.ModuleType("networkx.classes.graph")
    graph_class = type("Graph", (), {"__module__": "networkx.classes.graph"})
    module.Graph = graph_class  # type: ignore[attr-defined]
    saved = sys.modules.get("networkx.classes.graph")
    sys.modules["networkx.classes.graph"] = module
    try:
        g = graph_class()
        adj: dict[int, dict[int, dict]] = {n: {} for n in IDS}
        for a, b in _edges():
            attrs: dict = {}
            adj[a][b] = attrs
            adj[b][a] = attrs
        g.__dict__.update({"graph": {}, "_node": {n: {"point": points[n]} for n in IDS}, "_adj": adj})
        path.write_bytes(pickle.dumps(g, protocol=4))
    finally:
        if saved is None:
            del sys.modules["networkx.classes.graph"]
        else:
            sys.modules["networkx.classes.graph"] = saved


def _write_mesh(path: Path, dataset: Dataset) -> None:
    """A closed box (z up, as SoundSpaces' meshes) one grid step around the points, 2.5 m high."""
    lo, hi, top = -dataset.grid, 3 * dataset.grid, 2.5
    v = [(x, y, z) for z in (0.0, top) for y in (lo, hi) for x in (lo, hi)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    if path.suffix == ".glb":
        import trimesh

        path.write_bytes(trimesh.Trimesh(vertices=v, faces=faces, process=False).export(file_type="glb"))
        return
    lines = [
        "ply",
        "format ascii 1.0",
        f"element vertex {len(v)}",
        "property float x",
        "property float y",
        "property float z",
        f"element face {len(faces)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    lines += [f"{x} {y} {z}" for x, y, z in v] + [f"3 {a} {b} {c}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def episode(
    episode_id: str,
    start: int,
    rotation_deg: int,
    goal: int,
    geodesic: float,
    num_action: int,
    dataset: Dataset = REPLICA,
) -> dict:
    half = math.radians(rotation_deg) / 2
    return {
        "episode_id": episode_id,
        "scene_id": dataset.scene_id(),
        "start_position": list(habitat_point(start, dataset)),
        "start_rotation": [0.0, math.sin(half), 0.0, math.cos(half)],
        "info": {"geodesic_distance": geodesic, "num_action": num_action, "sound": "telephone"},
        "goals": [{"position": list(habitat_point(goal, dataset)), "radius": 1e-5}],
        "shortest_paths": None,
        "start_room": None,
    }


def build(
    root: Path,
    with_networkx: bool | None = None,
    dataset: Dataset = REPLICA,
    splits: tuple[str, ...] = ("train",),
) -> Fixture:
    """Writes the data folder under ``root`` and returns what the references need; the graph is
    pickled with networkx where it is installed (``with_networkx=None``), else with pickle alone."""
    if with_networkx is None:
        with_networkx = importlib.util.find_spec("networkx") is not None
    rng = np.random.default_rng(7)
    rate = dataset.sample_rate
    t = np.arange(rate) / rate
    sound = (0.4 * np.sin(2 * np.pi * 440 * t) + 0.1 * rng.standard_normal(rate)).astype(np.float32)
    fixture = Fixture(root=root, sound=sound, dataset=dataset)

    meta = root / "metadata" / dataset.name / SCENE
    meta.mkdir(parents=True)
    rows = [f"{n}\t{x}\t{y}\t{z}" for n in range(9) for x, y, z in [mesh_point(n, dataset)]]
    (meta / "points.txt").write_text("\n".join(rows) + "\n")
    _write_graph(meta / "graph.pkl", with_networkx, dataset)

    mesh = dataset.mesh_path(root)
    mesh.parent.mkdir(parents=True)
    _write_mesh(mesh, dataset)

    sounds = root / "sounds" / "1s_all"
    sounds.mkdir(parents=True)
    wavfile.write(sounds / "telephone.wav", rate, sound)

    for azimuth in (0, 90, 180, 270):
        folder = root / "binaural_rirs" / dataset.name / SCENE / str(azimuth)
        folder.mkdir(parents=True)
        for source in SOURCES:
            for receiver in IDS:
                if (receiver, source, azimuth) in MISSING_RIRS:
                    continue
                n = 1500 + 100 * receiver
                decay = np.exp(-np.arange(n) / 300.0)
                rir = (rng.standard_normal((n, 2)) * decay[:, None] * 0.3).astype(np.float32)
                fixture.rirs[(receiver, source, azimuth)] = rir
                wavfile.write(folder / f"{receiver}_{source}.wav", rate, rir)

    # Episode 0: start at node 6 (x 0, z −1) facing +z (rotation 180), goal node 0 two cells ahead.
    # Episode 1: start at node 2 (x 1, z 0) facing −x (rotation 90), goal node 8: turn right, walk
    # two cells along −z, stop.
    fixture.episodes = [
        episode("0", 6, 180, 0, 2 * dataset.grid, 3, dataset),
        episode("1", 2, 90, 8, 2 * dataset.grid, 4, dataset),
    ]
    for name in splits:  # the same episodes in each split asked for
        split = root / "datasets" / "audionav" / dataset.name / "v1" / f"{name}_telephone"
        (split / "content").mkdir(parents=True)
        with gzip.open(split / f"{name}_telephone.json.gz", "wt") as f:
            json.dump({"episodes": []}, f)
        with gzip.open(split / "content" / f"{SCENE}.json.gz", "wt") as f:
            json.dump({"episodes": fixture.episodes}, f)
    return fixture


class SoundSpacesReference:
    """SoundSpaces' agent on the fixture, as `SoundSpacesSim.step` and `_compute_audiogoal` do it."""

    def __init__(self, fixture: Fixture, episode: dict) -> None:
        self.fixture = fixture
        self.dataset = fixture.dataset
        point = lambda n: habitat_point(n, self.dataset)  # noqa: E731
        self.receiver = next(n for n in IDS if np.allclose(point(n), episode["start_position"]))
        self.source = next(n for n in IDS if np.allclose(point(n), episode["goals"][0]["position"]))
        y, w = episode["start_rotation"][1], episode["start_rotation"][3]
        self.rotation = round(math.degrees(2 * math.atan2(abs(y), w))) % 360

    def neighbours(self, node: int) -> list[int]:
        return [b if a == node else a for a, b in _edges() if node in (a, b)]

    def step(self, action: int) -> None:
        if action == 1:  # MOVE_FORWARD: the neighbour in the agent's orientation
            orientation = (270 - self.rotation) % 360
            p1 = habitat_point(self.receiver, self.dataset)
            for n in self.neighbours(self.receiver):
                p2 = habitat_point(n, self.dataset)
                direction = int(np.around(np.rad2deg(np.arctan2(p2[2] - p1[2], p2[0] - p1[0])))) % 360
                if direction == orientation:
                    self.receiver = n
                    break
        elif action == 2:
            self.rotation = (self.rotation + 90) % 360
        elif action == 3:
            self.rotation = (self.rotation - 90) % 360

    @property
    def azimuth(self) -> int:
        return -(self.rotation + 0) % 360

    def audiogoal(self) -> np.ndarray:
        """(2, sr): a one-second sound convolved in full mode, first second kept."""
        rate = self.dataset.sample_rate
        rir = self.fixture.rirs.get((self.receiver, self.source, self.azimuth))
        if rir is None:
            return np.zeros((2, rate))
        return np.array([fftconvolve(self.fixture.sound, rir[:, c]) for c in range(2)])[:, :rate]
