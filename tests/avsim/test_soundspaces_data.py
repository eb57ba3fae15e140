"""SoundSpaces 1.0 data through avsim: a fixture in exactly SoundSpaces' layout
(tests/helpers/soundspaces_fixture.py) against SoundSpaces' own rules re-implemented there — coordinates,
the azimuth folder of each heading, the audio (the sound convolved with that WAV, then the
SoundSpaces spectrogram), movement, metrics — and an error naming the file for each bad input."""

from __future__ import annotations

import gzip
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import avsim
import soundspaces_fixture as ss
from test_audio import reference_spectrogram

ACTIONS = {"stop": 0, "forward": 1, "left": 2, "right": 3}


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> ss.Fixture:
    return ss.build(tmp_path_factory.mktemp("soundspaces") / "data")


def make(root: Path, **config: Any) -> avsim.AudioGoalVectorEnv:
    settings: dict[str, Any] = {
        "preset": "soundspaces-replica",
        "data_root": str(root),
        "split": "train",
        "sample_rate": ss.SAMPLE_RATE,
        "sensors": ["depth", "waveform", "spectrogram"],
        "width": 16,
        "height": 16,
        "oracle_actions": True,
    }
    return avsim.AudioGoalVectorEnv(1, autoreset_mode="same_step", **{**settings, **config})


def pose(envs: avsim.AudioGoalVectorEnv) -> tuple[np.ndarray, int]:
    positions, trajectory, _ = envs.map_data(0)
    node, heading = trajectory[-1]
    return positions[node], heading


def test_nodes_stand_at_the_converted_points_and_episodes_start_where_they_say(data: ss.Fixture) -> None:
    envs = make(data.root)
    envs.reset(seed=0)
    positions, trajectory, goal = envs.map_data(0)
    # points.txt rows are (x, y, z) mesh, z up; nodes stand at habitat (x, z − 1.5528907, −y).
    expected = sorted(ss.habitat_point(n) for n in ss.IDS)
    assert sorted(map(tuple, np.round(positions, 5).tolist())) == expected  # point 4: not in the graph
    start, heading = trajectory[0]
    np.testing.assert_allclose(positions[start], ss.habitat_point(6), atol=1e-6)
    np.testing.assert_allclose(positions[goal], ss.habitat_point(0), atol=1e-6)
    assert heading == 2  # start_rotation 180° about +y
    episode = envs.episodes()[0]
    assert episode["scene"] == ss.SCENE and episode["sound"] == "telephone"
    assert episode["geodesic_distance_m"] == 1.0 and episode["oracle_action_count"] == 3
    envs.close()


def test_each_step_hears_the_soundspaces_audio_of_its_pose(data: ss.Fixture) -> None:
    envs = make(data.root)
    obs, _ = envs.reset(seed=0)
    reference = ss.SoundSpacesReference(data, data.episodes[0])
    # Turns through all four azimuth folders, walks, bumps into the missing centre node and walls.
    # Turns through all four azimuth folders, walks, bumps into the missing centre node and a wall,
    # and stands where an RIR file is missing (receiver 2, azimuth 90: silence).
    script = ["left", "forward", "right", "right", "forward", "left", "forward", "left", "forward", "right",
              "forward", "left", "forward", "forward", "forward", "left", "forward"]  # fmt: skip
    heard_folders = set()
    for k, action in enumerate([None, *script]):
        if action is not None:
            reference.step(ACTIONS[action])
            obs, _, terminated, truncated, _ = envs.step(np.array([ACTIONS[action]]))
            assert not (terminated[0] or truncated[0])
        position, heading = pose(envs)
        np.testing.assert_allclose(
            position, ss.habitat_point(reference.receiver), atol=1e-6, err_msg=f"step {k}"
        )
        assert 90 * heading == reference.rotation, f"step {k}"
        expected = reference.audiogoal()
        heard_folders.add((reference.azimuth, bool(np.any(expected))))
        scale = max(1e-3, float(np.abs(expected).max()))
        np.testing.assert_allclose(
            obs["waveform"][0], expected, atol=2e-5 * scale, rtol=0, err_msg=f"step {k}"
        )
        np.testing.assert_allclose(
            obs["spectrogram"][0], reference_spectrogram(expected.astype(np.float32)), atol=1e-3, rtol=0
        )
    assert {a for a, _ in heard_folders} == {0, 90, 180, 270}
    assert (90, False) in heard_folders  # a missing file is silence
    envs.close()


def test_episodes_replay_with_soundspaces_metrics(data: ss.Fixture) -> None:
    envs = make(data.root)
    _, infos = envs.reset(seed=0)
    finished: list[dict[str, float]] = []
    # Episode 0 with two wasted turns (5 actions for the oracle's 3), episode 1 by the oracle.
    wasted = [ACTIONS["left"], ACTIONS["right"]]
    for _ in range(20):
        action = wasted.pop(0) if wasted else int(infos["oracle_action"][0])
        _, _, terminated, truncated, infos = envs.step(np.array([action]))
        if terminated[0] or truncated[0]:
            finished.append({key: float(value[0]) for key, value in infos["final_info"]["episode"].items()})
            if len(finished) == 2:
                break
    first, second = finished
    # SoundSpaces: SPL = S·geodesic/max(geodesic, walked), SNA = S·num_action/max(num_action, actions).
    assert first["success"] == 1.0 and second["success"] == 1.0
    assert first["spl"] == pytest.approx(1.0) and first["sna"] == pytest.approx(3 / 5)
    assert second["spl"] == pytest.approx(1.0) and second["sna"] == pytest.approx(1.0)
    envs.close()


def test_a_graph_pickled_without_networkx_reads_the_same(data: ss.Fixture, tmp_path: Path) -> None:
    plain = ss.build(tmp_path / "data", with_networkx=False)
    a, b = make(data.root), make(plain.root)
    obs_a, _ = a.reset(seed=0)
    obs_b, _ = b.reset(seed=0)
    for action in [2, 1, 1, 3, 1]:
        np.testing.assert_array_equal(obs_a["waveform"], obs_b["waveform"])
        np.testing.assert_array_equal(obs_a["depth"], obs_b["depth"])
        obs_a, *_ = a.step(np.array([action]))
        obs_b, *_ = b.step(np.array([action]))
    a.close()
    b.close()


def test_other_sample_rates_resample_the_rirs(data: ss.Fixture) -> None:
    envs = make(data.root, sample_rate=16_000)
    obs, _ = envs.reset(seed=0)
    assert obs["spectrogram"].shape == (1, 65, 26, 2) and obs["waveform"].shape == (1, 2, 16_000)
    assert np.abs(obs["waveform"]).max() > 0
    envs.close()


def test_mp3d_data_reads_with_its_offsets_grid_rate_and_glb_mesh(tmp_path: Path) -> None:
    data = ss.build(tmp_path / "data", dataset=ss.MP3D)
    envs = make(data.root, preset="soundspaces-mp3d", sample_rate=ss.MP3D.sample_rate)
    obs, _ = envs.reset(seed=0)
    positions, _, _ = envs.map_data(0)
    # MP3D: points.txt z − 1.5 m, a 1.0 m grid, 16 kHz RIRs, the scene's .glb (z up).
    expected = sorted(ss.habitat_point(n, ss.MP3D) for n in ss.IDS)
    assert sorted(map(tuple, np.round(positions, 5).tolist())) == expected
    assert obs["spectrogram"].shape == (1, 65, 26, 2)
    assert 0.0 < obs["depth"].min() and obs["depth"].max() < 1.0, "inside the box every ray hits a wall"
    reference = ss.SoundSpacesReference(data, data.episodes[0])
    for action in [None, "forward", "left", "forward", "right"]:
        if action is not None:
            reference.step(ACTIONS[action])
            obs, *_ = envs.step(np.array([ACTIONS[action]]))
        expected_audio = reference.audiogoal()
        scale = max(1e-3, float(np.abs(expected_audio).max()))
        np.testing.assert_allclose(obs["waveform"][0], expected_audio, atol=2e-5 * scale, rtol=0)
    envs.close()


def _copy(data: ss.Fixture, tmp_path: Path) -> Path:
    root = tmp_path / "data"
    shutil.copytree(data.root, root)
    return root


def test_bad_data_gives_an_error_naming_the_file(data: ss.Fixture, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="needs data_root"):
        avsim.AudioGoalVectorEnv(1, preset="soundspaces-replica")
    with pytest.raises(ValueError, match="is not a folder"):
        make(tmp_path / "nowhere")

    root = _copy(data, tmp_path)
    shutil.rmtree(root / "metadata")
    with pytest.raises(ValueError, match="metadata"):
        make(root)
    shutil.rmtree(root)

    root = _copy(data, tmp_path)
    points = root / "metadata" / "replica" / ss.SCENE / "points.txt"
    lines = points.read_text().splitlines()
    lines[2] = "2\t1.0\tnot-a-number\t1.55"
    points.write_text("\n".join(lines) + "\n")
    with pytest.raises(ValueError, match=r"points\.txt.*line 3.*not-a-number"):
        make(root)
    shutil.rmtree(root)

    root = _copy(data, tmp_path)
    (root / "metadata" / "replica" / ss.SCENE / "graph.pkl").write_bytes(b"\x80\x04garbage")
    with pytest.raises(ValueError, match=r"graph\.pkl"):
        make(root)
    shutil.rmtree(root)

    root = _copy(data, tmp_path)
    content = (
        root / "datasets" / "audionav" / "replica" / "v1" / "train_telephone" / "content" / "room_0.json.gz"
    )
    episodes = json.loads(gzip.decompress(content.read_bytes()))
    episodes["episodes"][1]["start_position"] = [0.25, 0.0, -0.25]
    content.write_bytes(gzip.compress(json.dumps(episodes).encode()))
    with pytest.raises(ValueError, match=r"room_0\.json\.gz.*episode 1.*start_position.*not a node"):
        make(root)
    shutil.rmtree(root)

    root = _copy(data, tmp_path)
    rir = root / "binaural_rirs" / "replica" / ss.SCENE / "180" / "6_0.wav"  # heard at the first step
    rir.write_bytes(b"RIFF\x00\x00\x00\x00not a wav file")
    envs = make(root)
    with pytest.raises(ValueError, match=r"6_0\.wav"):
        envs.reset(seed=0)
    shutil.rmtree(root)

    with pytest.raises(ValueError, match="split"):
        make(data.root, split="val")  # no val_telephone folder: the error lists the splits there


def _read_as_soundspaces_does(root: Path, scene: str) -> None:
    """The export through SoundSpaces' own readers: ``load_metadata`` (np.loadtxt, pickle.load of a
    networkx graph), ``position_encoding`` lookups of the episodes' positions, graph geodesics, the
    RIR file of the start pose (``wavfile.read``: stereo float32)."""
    nx = pytest.importorskip("networkx")
    import pickle

    from scipy.io import wavfile

    meta = root / "metadata" / "replica" / scene
    rows = np.loadtxt(meta / "points.txt", delimiter="\t")
    points = list(zip(rows[:, 1], rows[:, 3] - 1.5528907, -rows[:, 2], strict=True))
    graph = pickle.loads((meta / "graph.pkl").read_bytes())
    assert isinstance(graph, nx.Graph) and graph.number_of_nodes() == len(points)
    encode = "{:.2f}_{:.2f}_{:.2f}".format
    index = {encode(*graph.nodes[n]["point"]): n for n in graph.nodes}
    for n in graph.nodes:
        np.testing.assert_allclose(graph.nodes[n]["point"], points[n], atol=1e-5)
    content = root / "datasets/audionav/replica/v1/train_telephone/content" / f"{scene}.json.gz"
    episodes = json.loads(gzip.decompress(content.read_bytes()))["episodes"]
    for e in episodes:
        start, goal = index[encode(*e["start_position"])], index[encode(*e["goals"][0]["position"])]
        hops = nx.shortest_path_length(graph, start, goal)
        assert hops * 0.5 == pytest.approx(e["info"]["geodesic_distance"])
        y, w = e["start_rotation"][1], e["start_rotation"][3]
        azimuth = -round(np.degrees(2 * np.arctan2(abs(y), w))) % 360
        rate, rir = wavfile.read(
            root / "binaural_rirs/replica" / scene / str(azimuth) / f"{start}_{goal}.wav"
        )
        assert rate == 44_100 and rir.dtype == np.float32 and rir.ndim == 2 and rir.shape[1] == 2


def test_exported_scenes_read_back_with_the_same_episodes_and_observations(tmp_path: Path) -> None:
    export = avsim.SoundSpacesExport(
        tmp_path / "data", preset="replica", scenes=1, episodes=2, sources=1, seed=3
    )
    written = [export.export_scene(split, index) for split, index in export.scenes()]
    assert [w["split"] for w in written] == ["train", "val", "test"]
    assert all(w["rirs"] == 4 * w["nodes"] for w in written)
    root = Path(export.finish())
    for split in ("train", "val", "test"):
        for setting in ("telephone", "multiple"):
            assert (
                root / "datasets/audionav/replica/v1" / f"{split}_{setting}" / f"{split}_{setting}.json.gz"
            ).is_file()
    with pytest.raises(RuntimeError, match="finished"):
        export.finish()
    _read_as_soundspaces_does(root, written[0]["name"])

    settings: dict[str, Any] = {
        "sample_rate": 44_100,
        "sensors": ["depth", "spectrogram"],
        "width": 24,
        "height": 24,
        "oracle_actions": True,
    }
    theirs = avsim.AudioGoalVectorEnv(
        1,
        autoreset_mode="same_step",
        preset="soundspaces-replica",
        data_root=str(root),
        split="train",
        **settings,
    )
    obs_theirs, infos = theirs.reset(seed=0)
    episodes = []
    observations = []
    stats = []
    step_in_episode = 0
    for _ in range(200):
        if step_in_episode == 0:
            episodes.append(theirs.episodes()[0])
        observations.append((step_in_episode, {k: v.copy() for k, v in obs_theirs.items()}))
        action = int(infos["oracle_action"][0])
        obs_theirs, _, terminated, truncated, infos = theirs.step(np.array([action]))
        step_in_episode += 1
        if terminated[0] or truncated[0]:
            stats.append({k: float(v[0]) for k, v in infos["final_info"]["episode"].items()})
            step_in_episode = 0
            if len(stats) == 2:
                break
    theirs.close()
    assert len(stats) == 2 and all(s["success"] == 1.0 for s in stats)

    # The same episodes, replayed on the procedural scene with avsim's own acoustics.
    dataset = tmp_path / "episodes.jsonl"
    dataset.write_text("".join(json.dumps(e) + "\n" for e in episodes))
    ours = avsim.AudioGoalVectorEnv(1, autoreset_mode="same_step", dataset=str(dataset), **settings)
    obs_ours, infos = ours.reset(seed=0)
    for k, (step, expected) in enumerate(observations):
        np.testing.assert_allclose(obs_ours["depth"], expected["depth"], atol=1e-5, err_msg=f"step {k}")
        if step < 2:  # SoundSpaces replays second t mod 2 of the 2.5 s telephone; we loop it
            np.testing.assert_allclose(
                obs_ours["spectrogram"], expected["spectrogram"], atol=2e-3, err_msg=f"step {k}"
            )
        obs_ours, _, terminated, truncated, infos = ours.step(infos["oracle_action"])
    ours.close()
