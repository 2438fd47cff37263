"""Facade-rectified views (sigframe/rectify.py): walls fitted to depth, the plane homography, their settings.

That the views read signs passed askew is tested on the simulated mall in test_signage.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sigframe.config import resolve_config
from sigframe.errors import ConfigError
from sigframe.rectify import WallViewParams, wall_planes, wall_view
from sigframe.types import CameraIntrinsics, Observation, Pose2D

K = CameraIntrinsics.from_hfov(640, 480, 70.5)


def _camera(yaw: float, height: float = 1.1) -> np.ndarray:
    """world_T_camera of a level camera at (0, 0, height) looking along ``yaw`` (optical axis: camera z)."""
    T = np.eye(4)
    T[:3, 0] = (math.sin(yaw), -math.cos(yaw), 0.0)
    T[:3, 1] = (0.0, 0.0, -1.0)
    T[:3, 2] = (math.cos(yaw), math.sin(yaw), 0.0)
    T[:3, 3] = (0.0, 0.0, height)
    return T


def _frame(T: np.ndarray, planes: list[tuple[np.ndarray, float]]) -> Observation:
    """The depth a camera at ``T`` sees of the planes n . x = d (world frame; the nearest hit per pixel)."""
    jj, ii = np.meshgrid(np.arange(K.width) + 0.5, np.arange(K.height) + 0.5)
    rays = np.stack([(jj - K.cx) / K.fx, (ii - K.cy) / K.fy, np.ones_like(jj)], axis=-1) @ T[:3, :3].T
    depth = np.full(jj.shape, np.inf)
    for n, d in planes:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (d - T[:3, 3] @ n) / (rays @ n)  # rays have unit depth: t is the depth along the optical axis
        depth = np.where((t > 0) & (t < depth), t, depth)
    depth = np.where(np.isfinite(depth), depth, np.nan).astype(np.float32)
    rgb = np.full((K.height, K.width, 3), 128, np.uint8)
    return Observation(0.0, Pose2D(0, 0, 0), rgb, depth, K, T, None, np.eye(4))


FLOOR = (np.array([0.0, 0.0, 1.0]), 0.0)
LEFT_WALL = (np.array([0.0, 1.0, 0.0]), 2.0)  # y = 2, along a corridor running in x


def test_a_corridor_wall_passed_edge_on_is_fitted_and_a_wall_faced_head_on_is_left_to_the_camera():
    obs = _frame(_camera(math.radians(15)), [FLOOR, LEFT_WALL])
    [wall] = wall_planes(obs, WallViewParams())  # the floor is not a wall
    assert np.allclose(wall.normal, (0, -1), atol=0.01)  # toward the camera
    assert wall.origin[1] == pytest.approx(2.0, abs=0.02)
    assert np.allclose(wall.along, (1, 0), atol=0.01)  # to the right of someone facing the wall (+y)
    assert wall.incidence_deg > 55
    assert wall.z[0] > 0.0 and wall.z[1] > 1.5
    head_on = _frame(_camera(0.0), [FLOOR, (np.array([1.0, 0.0, 0.0]), 3.0)])
    assert wall_planes(head_on, WallViewParams()) == []
    assert len(wall_planes(head_on, WallViewParams(min_incidence_deg=0))) == 1


def test_the_view_maps_a_point_of_the_wall_to_where_the_camera_sees_it():
    T = _camera(math.radians(15))
    obs = _frame(T, [FLOOR, LEFT_WALL])
    wall = wall_planes(obs, WallViewParams())[0]
    view, view_to_image, view_to_plane = wall_view(obs, wall, max_side_px=800)
    assert max(view.shape[:2]) <= 800
    point = np.array([5.0, 2.0, 1.6])  # on the wall
    cam = np.linalg.inv(T) @ np.append(point, 1.0)
    seen = np.array([K.fx * cam[0] / cam[2] + K.cx, K.fy * cam[1] / cam[2] + K.cy])
    u = (point[:2] - wall.origin) @ wall.along
    pixel = np.linalg.solve(view_to_plane, [u, point[2], 1.0])
    mapped = view_to_image @ pixel
    assert np.allclose(mapped[:2] / mapped[2], seen, atol=0.5)
    above = np.linalg.solve(view_to_plane, [u, point[2] + 0.5, 1.0])
    assert above[1] / above[2] < pixel[1] / pixel[2]  # world up is up in the view


def test_wall_views_are_a_run_setting_with_checked_bounds():
    cfg = resolve_config({"run": {"wall_views": {"max_walls": 1}}})
    assert cfg.run.wall_views == WallViewParams(max_walls=1)
    assert resolve_config({}).run.wall_views is None
    with pytest.raises(ConfigError, match=r"run.wall_views.min_incidence_deg"):
        resolve_config({"run": {"wall_views": {"min_incidence_deg": 95}}})


class _Spotter:
    """Reads ``camera`` in the camera's image and ``view`` in any other (a rectified view), at fixed boxes."""

    def __init__(self, camera_quad, camera, view_quad, view):
        self.camera_quad, self.camera, self.view_quad, self.view = camera_quad, camera, view_quad, view

    def spot(self, rgb):
        from sigframe.types import TextRegion

        if rgb.shape[:2] == (K.height, K.width):
            quad, (text, score) = self.camera_quad, self.camera
        else:
            quad, (text, score) = self.view_quad, self.view
        return [TextRegion(np.asarray(quad, np.float32), text, score, 0.9, np.ones(4, np.float32) / 2, None)]


def test_a_view_keeps_the_reading_with_more_confident_characters_in_the_cameras_pixels():
    from sigframe.rectify import spot_with_wall_views

    obs = _frame(_camera(math.radians(15)), [FLOOR, LEFT_WALL])
    params = WallViewParams()
    wall = wall_planes(obs, params)[0]
    _, view_to_image, view_to_plane = wall_view(obs, wall, params.max_side_px)
    # a sign 6 m down the corridor (about 70 deg off its wall's normal), in the view and where the camera sees it
    u = np.linalg.solve(view_to_plane, [(np.array([6.0, 2.0]) - wall.origin) @ wall.along, 2.0, 1.0])
    c, r = u[:2] / u[2]
    view_quad = np.array([[c - 40, r - 12], [c + 40, r - 12], [c + 40, r + 12], [c - 40, r + 12]])
    seen = view_to_image @ np.column_stack([view_quad, np.ones(4)]).T
    camera_quad = (seen[:2] / seen[2]).T
    fragment = spot_with_wall_views(
        _Spotter(camera_quad, ("Briol House", 0.91), view_quad, ("Briol", 1.0)), obs, params
    )
    assert [r.text for r in fragment] == ["Briol House"]  # 10 x 0.91 confident characters against 5 x 1.0
    k_or_krys = _Spotter(camera_quad, ("K", 0.3), view_quad, ("Krys", 0.98))
    [read] = spot_with_wall_views(k_or_krys, obs, params)
    assert read.text == "Krys" and np.allclose(read.quad, camera_quad, atol=1.0)  # back in the camera's pixels
    head_on = WallViewParams(min_incidence_deg=80)  # the sign is nearer its normal than that: the camera's stays
    assert [r.text for r in spot_with_wall_views(k_or_krys, obs, head_on)] == ["K"]


def _wall_points(seed: int) -> np.ndarray:
    """Points (N, 2) of a frame's walls seen from above: up to three noisy lines and clutter; some repeated."""
    g = np.random.default_rng(seed)
    n = int(g.integers(30, 3000))
    parts = []
    for _ in range(int(g.integers(1, 4))):
        m, angle, origin = int(n * g.uniform(0.1, 0.6)), g.uniform(0, math.pi), g.uniform(-5, 5, 2)
        along, normal = np.array([math.cos(angle), math.sin(angle)]), np.array([-math.sin(angle), math.cos(angle)])
        parts.append(origin + g.uniform(-4, 4, (m, 1)) * along + g.normal(0, 0.02, (m, 1)) * normal)
    parts.append(g.uniform(-6, 6, (max(2, n - sum(map(len, parts))), 2)))
    xy = np.concatenate(parts)
    return np.round(xy, 2) if seed % 2 else xy  # rounded: equal points, which make no line


def test_the_one_pass_ransac_makes_scikit_images_decisions_and_leaves_the_generator_where_it_does():
    import warnings

    from skimage.measure import LineModelND, ransac

    from sigframe.rectify import ransac_line

    stops = 0
    for seed in range(40):
        xy = _wall_points(seed)
        ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
        for _ in range(3):  # walls fitted in turn from one generator, as wall_planes does
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                model, expected = ransac(
                    xy, LineModelND, min_samples=2, residual_threshold=0.06, max_trials=100, rng=theirs
                )
            inliers = ransac_line(xy, 0.06, 100, ours)
            assert (inliers is None) == (model is None), seed
            if inliers is None:
                break
            np.testing.assert_array_equal(inliers, expected)
            assert ours.bit_generator.state == theirs.bit_generator.state, seed
            stops += inliers.mean() > 0.6  # an outlier-free pair is then certain within 100: it stops early
            if (~inliers).sum() < 2:
                break
            xy = xy[~inliers]
    assert stops > 0
    with pytest.raises(ValueError, match="a line needs 2 points, got 1"):
        ransac_line(np.zeros((1, 2)), 0.06, 100, np.random.default_rng(0))
