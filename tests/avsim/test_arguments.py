"""Arguments as users pass them: every point, size, direction, per-band value and signal of the
Python surface accepts tuples, lists and numpy arrays (float32 / float64 / int, strided, reversed,
Fortran order) with the same result; a wrong length or a non-finite value raises ValueError naming
the argument, and something that is not numbers raises TypeError naming it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest

import avsim
from avsim._native import _testing

SCENE = avsim.Scene.shoebox((6.0, 3.0, 5.0), 0.3)
GRAPH = SCENE.nav_graph()
EYE = (2.0, 1.25, 2.5)
SOURCE = (4.5, 1.25, 3.5)


def _forms_1d(values: list[float]) -> dict[str, Any]:
    """The same 1-D values as users hold them."""
    a = np.asarray(values, dtype=np.float64)
    return {
        "tuple": tuple(values),
        "list": list(values),
        "float32": a.astype(np.float32),
        "float64": a,
        "strided": np.repeat(a, 2)[::2],
        "reversed": a[::-1].copy()[::-1],
        "big-endian": a.astype(">f8"),
        "row of a 2-D array": np.stack([a, a + 1.0])[0],
    }


def _forms_2d(rows: list[list[float]]) -> dict[str, Any]:
    """The same 2-D values as users hold them."""
    a = np.asarray(rows, dtype=np.float64)
    return {
        "list of tuples": [tuple(r) for r in rows],
        "list of lists": [list(r) for r in rows],
        "float32": a.astype(np.float32),
        "float64": a,
        "fortran": np.asfortranarray(a),
        "strided": np.repeat(a, 2, axis=0)[::2],
        "transposed view": np.ascontiguousarray(a.T).T,
    }


@dataclass(frozen=True)
class Arg:
    """One argument of one function: how to call it, its canonical value and how to break it."""

    name: str
    call: Callable[[Any], Any]
    value: list[Any]
    wrong_length: Any
    non_finite: Any
    #: None is a valid value (it means "no range").
    none_ok: bool = False

    def forms(self) -> dict[str, Any]:
        return _forms_2d(self.value) if isinstance(self.value[0], list) else _forms_1d(self.value)


def _rir(**kwargs: Any) -> np.ndarray:
    args = {"scene": SCENE, "source": SOURCE, "receiver": EYE, **kwargs}
    return avsim.binaural_rir(args["scene"], args["source"], args["receiver"], 30.0, quality="fast")


def _drr(**kwargs: Any) -> np.ndarray:
    args = {"source": SOURCE, "receivers": [EYE, (1.0, 1.25, 1.0)], **kwargs}
    return avsim.direct_to_reverberant_ratio(SCENE, args["source"], args["receivers"], quality="fast")


def _stats(**kwargs: Any) -> np.ndarray:
    args = {"source": SOURCE, "receivers": [EYE], **kwargs}
    stats = _testing.acoustic_field_stats(SCENE, args["source"], args["receivers"], num_rays=2000, yaws=[0.0])
    return stats["rir0"]


def _env_range(value: Any) -> None:
    avsim.BatchEnv(1, {"num_scenes": 1}).set_distance_range(value)


NAN = float("nan")
WAVE = np.sin(np.linspace(0.0, 50.0, 2 * 400)).reshape(2, 400).tolist()
RIR = [[1.0, 0.5, 0.25, 0.0], [0.0, 1.0, 0.5, 0.25]]
SOUND = np.cos(np.linspace(0.0, 30.0, 8000)).tolist()

ARGS = [
    Arg("size", lambda v: avsim.Scene.shoebox(v, 0.2).bounds, [4.0, 3.0, 5.0], (4.0, 3.0), (4.0, NAN, 5.0)),
    Arg(
        "absorption",
        lambda v: _rir(scene=avsim.Scene.shoebox((6.0, 3.0, 5.0), v)),
        [0.1, 0.2, 0.3, 0.3, 0.4, 0.5, 0.5],
        [0.1, 0.2],
        [0.1, 0.2, 0.3, np.inf, 0.4, 0.5, 0.5],
    ),
    Arg("position", lambda v: SCENE.render(v, 0.0, 8, 8)["depth"], list(EYE), [2.0, 1.25], [2.0, NAN, 2.5]),
    Arg("source", lambda v: _rir(source=v), list(SOURCE), [4.5, 1.25, 3.5, 0.0], [NAN, 1.25, 3.5]),
    Arg("receiver", lambda v: _rir(receiver=v), list(EYE), [2.0], [2.0, 1.25, -np.inf]),
    Arg("source", lambda v: _drr(source=v), list(SOURCE), [[4.5, 1.25, 3.5]], [4.5, NAN, 3.5]),
    Arg(
        "receivers",
        lambda v: _drr(receivers=v),
        [list(EYE), [1.0, 1.25, 1.0]],
        [[2.0, 1.25], [1.0, 1.25]],
        [list(EYE), [1.0, NAN, 1.0]],
    ),
    Arg("point", GRAPH.nearest_node, [1.1, 0.0, 2.9], [1.1, 0.0], [NAN, 0.0, 2.9]),
    Arg("range", _env_range, [1.0, 3.0], [1.0, 2.0, 3.0], [1.0, np.inf], none_ok=True),
    Arg("waveform", lambda v: avsim.spectrogram(v, 16000), WAVE, WAVE[:1], [WAVE[0], [NAN] * 400]),
    Arg(
        "origins",
        lambda v: _testing.cast_rays(SCENE, v, [[1.0, 0.0, 0.0]] * 2),
        [list(EYE), [1.0, 1.0, 1.0]],
        [[2.0, 1.25, 2.5, 0.0], [1.0, 1.0, 1.0, 0.0]],
        [list(EYE), [1.0, 1.0, NAN]],
    ),
    Arg(
        "dirs",
        lambda v: _testing.cast_rays(SCENE, [EYE, EYE], v),
        [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
        [[1.0, 0.0], [0.0, 0.0]],
        [[1.0, 0.0, 0.0], [0.0, np.inf, -1.0]],
    ),
    Arg(
        "vertices",
        lambda v: _testing.scene_from_arrays(v, np.array([[0, 1, 2]], np.uint32)).bounds,
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        [[0.0, 0.0, 0.0], [1.0, NAN, 0.0], [0.0, 0.0, 1.0]],
    ),
    Arg("sound_samples", lambda v: _testing.step_audio(v, RIR, 0, 8000), SOUND, [SOUND], [*SOUND[:-1], NAN]),
    Arg("rir", lambda v: _testing.step_audio(SOUND, v, 0, 8000), RIR, RIR[:1], [RIR[0], [NAN] * 4]),
    Arg("source", lambda v: _stats(source=v), list(SOURCE), [4.5, 1.25], [4.5, 1.25, NAN]),
    Arg("receivers", lambda v: _stats(receivers=v), [list(EYE)], [[2.0, 1.25]], [[2.0, NAN, 2.5]]),
]
IDS = [f"{a.name}-{i}" for i, a in enumerate(ARGS)]


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and np.array_equal(a, b, equal_nan=True)
    return a == b


@pytest.mark.parametrize("arg", ARGS, ids=IDS)
def test_tuples_lists_and_numpy_arrays_give_the_same_result(arg: Arg) -> None:
    forms = arg.forms()
    expected = arg.call(forms.pop("float64"))
    for form, value in forms.items():
        assert _same(arg.call(value), expected), f"{arg.name} as {form}"


@pytest.mark.parametrize("arg", ARGS, ids=IDS)
def test_wrong_length_raises_value_error_naming_the_argument(arg: Arg) -> None:
    with pytest.raises(ValueError, match=f"invalid {arg.name}"):
        arg.call(arg.wrong_length)
    with pytest.raises(ValueError, match=f"invalid {arg.name}"):
        arg.call(np.asarray(arg.wrong_length, dtype=np.float32))


@pytest.mark.parametrize("arg", ARGS, ids=IDS)
def test_non_finite_value_raises_value_error_naming_the_argument(arg: Arg) -> None:
    with pytest.raises(ValueError, match=f"invalid {arg.name}.*finite"):
        arg.call(arg.non_finite)
    with pytest.raises(ValueError, match=f"invalid {arg.name}.*finite"):
        arg.call(np.asarray(arg.non_finite, dtype=np.float32))


@pytest.mark.parametrize("arg", ARGS, ids=IDS)
@pytest.mark.parametrize("junk", ["1, 2, 3", None, {"x": 1.0}], ids=["str", "None", "dict"])
def test_something_that_is_not_numbers_raises_type_error_naming_the_argument(arg: Arg, junk: Any) -> None:
    if junk is None and arg.none_ok:
        arg.call(None)
        return
    with pytest.raises(TypeError, match=f"invalid {arg.name}"):
        arg.call(junk)


def test_shoebox_takes_one_broadband_absorption_as_a_number() -> None:
    for absorption in (0.25, np.float32(0.25), np.float64(0.25), [0.25], (0.25,), np.array([0.25])):
        scene = avsim.Scene.shoebox((7, 3, 5), absorption)
        assert scene.bounds == ((0.0, 0.0, 0.0), (7.0, 3.0, 5.0))
    one = avsim.binaural_rir(avsim.Scene.shoebox((7, 3, 5), 0.25), SOURCE, EYE, 0.0, quality="fast")
    seven = avsim.binaural_rir(avsim.Scene.shoebox((7, 3, 5), [0.25] * 7), SOURCE, EYE, 0.0, quality="fast")
    assert np.array_equal(one, seven), "a scalar means the same coefficient in every band"
    with pytest.raises(ValueError, match="absorption"):
        avsim.Scene.shoebox((7, 3, 5), [0.25, 0.5])


def test_positions_from_the_nav_graph_go_back_in() -> None:
    """The issue's first example: what nav_graph() hands out is accepted where a point is expected."""
    eye = GRAPH.positions[0] + [0.0, 1.25, 0.0]
    assert SCENE.render(eye, 0.0, 8, 8)["depth"].shape == (8, 8)
    ear = GRAPH.positions[-1] + np.float32([0.0, 1.25, 0.0])
    assert avsim.binaural_rir(SCENE, eye, ear, 0.0, quality="fast").shape[0] == 2
    assert GRAPH.nearest_node(GRAPH.positions[3]) == 3
    receivers = GRAPH.positions[:5] + np.float32([0.0, 1.25, 0.0])
    assert avsim.direct_to_reverberant_ratio(SCENE, eye, receivers, quality="fast").shape == (5,)
    with pytest.raises(ValueError, match="receivers"):
        avsim.direct_to_reverberant_ratio(SCENE, eye, [], quality="fast")


def test_fortran_ordered_strided_and_float64_arrays_read_row_by_row() -> None:
    """Every memory layout of the same (M, 3) / (2, N) values gives the same result as C order."""
    receivers = np.ascontiguousarray(GRAPH.positions[:6] + np.float32([0.0, 1.25, 0.0]), dtype=np.float32)
    eye = receivers[0] + np.float32([0.3, 0.0, 0.2])
    expected = avsim.direct_to_reverberant_ratio(SCENE, eye, receivers, quality="fast")
    wide = np.zeros((6, 5), np.float32)
    wide[:, ::2] = receivers
    layouts = (np.asfortranarray(receivers), wide[:, ::2], np.asfortranarray(receivers, dtype=np.float64))
    for layout in layouts:
        assert not layout.flags.c_contiguous or layout.dtype != np.float32
        got = avsim.direct_to_reverberant_ratio(SCENE, eye, layout, quality="fast")
        np.testing.assert_array_equal(got, expected)
    signal = np.random.default_rng(0).standard_normal((2, 4000)).astype(np.float32)
    spec = avsim.spectrogram(signal, 16000)
    np.testing.assert_array_equal(avsim.spectrogram(np.asfortranarray(signal), 16000), spec)


def test_integer_points_and_numpy_scalars_are_numbers() -> None:
    assert SCENE.render((2, 1, 2), np.float32(45.0), 8, 8)["depth"].shape == (8, 8)
    assert SCENE.render(np.array([2, 1, 2], dtype=np.int32), np.int64(90), 8, 8)["depth"].shape == (8, 8)
    with pytest.raises(TypeError, match="position"):
        SCENE.render(np.array([True, False, True]), 0.0)


def test_actions_in_any_layout() -> None:
    env = avsim.AudioGoalVectorEnv(2, width=8, height=8, num_scenes=1, sources_per_scene=1)
    env.reset(seed=0)
    actions = np.array([[2, 9], [3, 9]], dtype=np.int64)[:, 0]  # a strided column
    assert not actions.flags.c_contiguous
    env.step(actions)
    env._native.step(actions)
    env.close()
