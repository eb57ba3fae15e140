"""Writes the seed inputs of the fuzz targets into seeds/<target>/ (small, valid files of every
variant each reader supports, from avsim itself, trimesh and the standard library).

    python crates/avsim/fuzz/make_seeds.py   # needs the project's .venv (avsim, numpy, trimesh)
"""

from __future__ import annotations

import io
import json
import pickle
import struct
import tempfile
import wave
from pathlib import Path

import numpy as np
import trimesh

import avsim
from avsim._native import _testing

SEEDS = Path(__file__).resolve().parent / "seeds"


def _put(target: str, name: str, data: bytes) -> None:
    folder = SEEDS / target
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_bytes(data)


def meshes() -> None:
    shoebox = avsim.Scene.shoebox((2.0, 1.5, 3.0), 0.2)
    tri = _testing.scene_from_arrays(
        np.float32([[0, 0, 0], [1, 0, 0], [0, 0, 1], [1, 0, 1]]), np.uint32([[0, 1, 2], [1, 3, 2]])
    )
    with tempfile.TemporaryDirectory() as tmp:
        for name, scene in (("shoebox", shoebox), ("quad", tri)):
            for ext in ("obj", "ply"):
                path = Path(tmp) / f"{name}.{ext}"
                scene.export(path)
                _put(f"mesh_{ext}", f"{name}.{ext}", path.read_bytes())
    obj = (
        b"# comment\nmtllib m.mtl\no a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0 0.5 0.5 0.5\nvt 0 0\nvn 0 0 1\n"
        b"usemtl tile\ng walls\nf 1/1/1 2/1/1 3/1/1\nf -1 -2 -3\nf 1//1 2//1 4//1 3//1\n"
    )
    _put("mesh_obj", "features.obj", obj)
    ascii_ply = (
        b"ply\nformat ascii 1.0\ncomment avsim material 0 carpet\nelement vertex 3\nproperty float x\n"
        b"property float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        b"element face 1\nproperty list uchar int vertex_indices\nproperty int material_index\nend_header\n"
        b"0 0 0 255 0 0\n1 0 0 0 255 0\n0 0 1 0 0 255\n3 0 1 2 0\n"
    )
    _put("mesh_ply", "ascii.ply", ascii_ply)
    header = (
        b"ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\n"
        b"property double z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n"
    )
    body = struct.pack(">9d", 0, 0, 0, 1, 0, 0, 0, 0, 1) + struct.pack(">B3I", 3, 0, 1, 2)
    _put("mesh_ply", "big_endian.ply", header + body)
    box = trimesh.creation.box((1.0, 2.0, 3.0))
    _put("mesh_gltf", "box.glb", box.export(file_type="glb"))
    _put("mesh_gltf", "box.gltf", json.dumps(_embedded_gltf(box)).encode())
    scene = trimesh.Scene()
    scene.add_geometry(box, transform=trimesh.transformations.translation_matrix([1, 0, 0]))
    scene.add_geometry(trimesh.creation.icosphere(subdivisions=0), transform=np.eye(4))
    _put("mesh_gltf", "two_nodes.glb", scene.export(file_type="glb"))


def _embedded_gltf(mesh: trimesh.Trimesh) -> dict:
    files = trimesh.exchange.gltf.export_gltf(mesh, embed_buffers=True)
    return json.loads(files["model.gltf"])


def wavs() -> None:
    t = np.arange(200) / 8000.0
    tone = 0.5 * np.sin(2 * np.pi * 440 * t)
    for bits, dtype in ((8, np.uint8), (16, np.int16), (24, None), (32, np.int32)):
        for channels in (1, 2):
            buf = io.BytesIO()
            with wave.open(buf, "wb") as w:
                w.setnchannels(channels)
                w.setsampwidth(bits // 8)
                w.setframerate(8000)
                x = np.repeat(tone[:, None], channels, axis=1).reshape(-1)
                if bits == 8:
                    raw = ((x + 1) * 127.5).astype(np.uint8).tobytes()
                elif bits == 24:
                    ints = (x * (2**23 - 1)).astype("<i4")
                    raw = b"".join(int(v).to_bytes(3, "little", signed=True) for v in ints)
                else:
                    raw = (x * (2 ** (bits - 1) - 1)).astype(dtype).tobytes()
                w.writeframes(raw)
            _put("wav", f"pcm{bits}_{channels}ch.wav", buf.getvalue())
    samples = tone.astype("<f4").tobytes()
    fmt = struct.pack("<HHIIHH", 3, 1, 16000, 16000 * 4, 4, 32)
    data = b"data" + struct.pack("<I", len(samples)) + samples
    riff = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt + data
    _put("wav", "float32.wav", b"RIFF" + struct.pack("<I", len(riff)) + riff)


def configs() -> None:
    examples = [
        {},
        {"preset": "mp3d", "split": "val", "sounds": "multiple", "sensors": ["depth", "rgb", "spectrogram"]},
        {"task": "audiopointgoal", "width": 64, "height": 48, "hfov": 70.0, "sample_rate": 44100},
        {"sensors": ["waveform", "pointgoal"], "max_steps": 10, "seed": 3, "oracle_actions": True},
        {"goal_info": True, "num_scenes": 2, "sources_per_scene": 4, "acoustic_quality": "accurate"},
        {"autoreset_mode": "same_step", "frame_cache_frames": 10, "rir_cache_entries": 5},
        {"precompute": False, "field_cache_entries": 3, "frame_cache_mb": 1, "rir_cache_mb": 1},
        {"dataset": "/nonexistent/episodes.jsonl"},
    ]
    for i, config in enumerate(examples):
        _put("env_config", f"config{i}.json", json.dumps(config).encode())


def datasets() -> None:
    env = avsim.BatchEnv(3, {"num_scenes": 2, "sources_per_scene": 2, "width": 8, "height": 8})
    env.reset()
    lines = [json.dumps(e) for e in env.current_episodes()]
    _put("episode_dataset", "three.jsonl", ("\n".join(lines) + "\n").encode())
    _put("episode_dataset", "blank_lines.jsonl", ("\n" + lines[0] + "\n\n  \n" + lines[1]).encode())


def soundspaces() -> None:
    """A 3×3 grid scene in SoundSpaces' files: graph pickles (networkx, protocols 2, 4, 5; plain
    float points), points.txt, and the JSON of an episode file."""
    import networkx as nx

    ids = [0, 1, 2, 3, 5, 6, 7, 8]
    point = {n: (0.5 * (n % 3), 0.0, -0.5 * (n // 3)) for n in range(9)}
    graph = nx.Graph()
    for n in ids:
        graph.add_node(n, point=tuple(np.float64(v) for v in point[n]))
    graph.add_edges_from((a, b) for a in ids for b in ids if a < b and (b - a == 3 or (b - a == 1 and b % 3)))
    for protocol in (2, 4, 5):
        _put("soundspaces_graph", f"networkx_p{protocol}.pkl", pickle.dumps(graph, protocol=protocol))
    plain = nx.Graph()
    plain.add_nodes_from((n, {"point": point[n]}) for n in ids)
    plain.add_edges_from(graph.edges)
    _put("soundspaces_graph", "float_points.pkl", pickle.dumps(plain))
    rows = "".join(f"{n}\t{x}\t{-z}\t{y + 1.5528907}\n" for n, (x, y, z) in point.items())
    _put("soundspaces_points", "points.txt", rows.encode())
    _put("soundspaces_points", "float_index.txt", rows.replace("\t", " ").replace("0 ", "0.0 ", 1).encode())
    episode = {
        "episode_id": "0",
        "scene_id": "replica/room_0/habitat/mesh_semantic.ply",
        "start_position": list(point[6]),
        "start_rotation": [0.0, 1.0, 0.0, 6.123e-17],
        "info": {"geodesic_distance": 1.0, "num_action": 3, "sound": "telephone"},
        "goals": [{"position": list(point[0]), "radius": 1e-5}],
        "shortest_paths": None,
    }
    _put("soundspaces_episodes", "one.json", json.dumps({"episodes": [episode]}).encode())
    _put("soundspaces_episodes", "empty.json", b'{"episodes": []}')


if __name__ == "__main__":
    meshes()
    wavs()
    configs()
    datasets()
    soundspaces()
    for folder in sorted(SEEDS.iterdir()):
        files = list(folder.iterdir())
        print(folder.name, len(files), "files", sum(f.stat().st_size for f in files), "bytes")
