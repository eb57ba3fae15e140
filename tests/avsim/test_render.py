"""Scene.render and the ray hooks: shapes, dtypes, analytic depth, conventions, bad input."""

import math

import numpy as np
import pytest

import avsim
from avsim._native import _testing


@pytest.fixture(scope="module")
def shoebox() -> avsim.Scene:
    return avsim.Scene.shoebox((4.0, 3.0, 5.0), [0.2])


def test_shapes_and_dtypes(shoebox: avsim.Scene) -> None:
    out = shoebox.render((2.0, 1.25, 2.5), 0.0)
    assert out["depth"].shape == (128, 128) and out["depth"].dtype == np.float32
    assert out["rgb"].shape == (128, 128, 3) and out["rgb"].dtype == np.uint8
    out = shoebox.render((2.0, 1.25, 2.5), 90.0, width=64, height=32, hfov=70.0)
    assert out["depth"].shape == (32, 64) and out["rgb"].shape == (32, 64, 3)


def test_facing_a_wall_gives_its_distance_as_z_depth(shoebox: avsim.Scene) -> None:
    # 60 deg x ~34 deg: every pixel sees the z = 0 wall, 3 m ahead; z-depth, not ray length.
    out = shoebox.render((2.0, 1.25, 3.0), 0.0, width=64, height=32, hfov=60.0)
    np.testing.assert_allclose(out["depth"], 3.0, atol=1e-4)


def test_yaw_convention_and_image_orientation(shoebox: avsim.Scene) -> None:
    eye = (1.0, 1.25, 2.0)
    for yaw, wall in [(0.0, 2.0), (90.0, 1.0), (180.0, 3.0), (270.0, 3.0)]:
        depth = shoebox.render(eye, yaw, width=2, height=2, hfov=10.0)["depth"]
        np.testing.assert_allclose(depth, wall, atol=1e-4, err_msg=f"yaw {yaw}")
    big = avsim.Scene.shoebox((20.0, 3.0, 20.0), [0.2])
    depth = big.render((10.0, 1.25, 10.0), 0.0, width=32, height=32, hfov=90.0)["depth"]
    tan_top = 1.0 - 1.0 / 32  # vertical tangent of the top row's centre at 90 deg, square image
    assert depth[0, 16] == pytest.approx((3.0 - 1.25) / tan_top, abs=1e-4)  # ceiling
    assert depth[31, 16] == pytest.approx(1.25 / tan_top, abs=1e-4)  # floor


def test_rgb_is_lit_and_deterministic(shoebox: avsim.Scene) -> None:
    a = shoebox.render((2.0, 1.25, 2.5), 45.0, width=32, height=32)["rgb"]
    b = shoebox.render((2.0, 1.25, 2.5), 45.0, width=32, height=32)["rgb"]
    np.testing.assert_array_equal(a, b)
    assert a.max() > 0 and len(np.unique(a.reshape(-1, 3), axis=0)) > 1


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"width": 0}, "width"),
        ({"width": 100000}, "width"),
        ({"height": -3}, "height"),
        ({"hfov": 180.0}, "hfov"),
        ({"hfov": float("nan")}, "hfov"),
    ],
)
def test_bad_camera_raises_value_error_naming_it(shoebox: avsim.Scene, kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        shoebox.render((2.0, 1.25, 2.5), 0.0, **kwargs)


def test_bad_pose_raises_value_error(shoebox: avsim.Scene) -> None:
    with pytest.raises(ValueError, match="position"):
        shoebox.render((float("nan"), 1.25, 2.5), 0.0)
    with pytest.raises(ValueError, match="yaw"):
        shoebox.render((2.0, 1.25, 2.5), math.inf)


def test_cast_rays_hook_matches_analytic_walls(shoebox: avsim.Scene) -> None:
    origins = np.tile(np.float32([1.0, 1.5, 2.0]), (6, 1))
    dirs = np.float32([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    for threads in (1, 2):
        d = _testing.cast_rays(shoebox, origins, dirs, threads)
        np.testing.assert_allclose(d, [3.0, 1.0, 1.5, 1.5, 3.0, 2.0], atol=1e-5)
    outward = _testing.cast_rays(shoebox, np.float32([[10.0, 1.0, 1.0]]), np.float32([[1.0, 0.0, 0.0]]))
    assert np.isinf(outward[0])
    with pytest.raises(ValueError, match="dirs"):
        _testing.cast_rays(shoebox, origins, dirs[:, :2].copy())


def test_scene_from_arrays_round_trips_the_fixture() -> None:
    vertices, triangles = _testing.box_apartment_arrays(0, 7)
    assert vertices.dtype == np.float32 and triangles.dtype == np.uint32
    scene = _testing.scene_from_arrays(vertices, triangles)
    assert scene.num_triangles == len(triangles)
    with pytest.raises(ValueError):
        _testing.scene_from_arrays(vertices, np.uint32([[0, 1, 10**9]]))
    assert "_cast_rays" not in avsim.__all__
