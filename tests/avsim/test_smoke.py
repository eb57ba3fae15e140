"""The native module imports and the first binding works."""

import pytest

import avsim


def test_shoebox_scene_has_twelve_triangles() -> None:
    scene = avsim.Scene.shoebox((4.0, 3.0, 5.0), [0.2])
    assert scene.num_triangles == 12
    assert scene.bounds == ((0.0, 0.0, 0.0), (4.0, 3.0, 5.0))


def test_bad_absorption_raises_value_error_naming_it() -> None:
    with pytest.raises(ValueError, match="absorption"):
        avsim.Scene.shoebox((4.0, 3.0, 5.0), [1.5])
