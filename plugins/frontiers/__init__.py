"""Frontier detection (paper IV-C: after Umari and Mukhopadhyay, IROS 2017)."""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import cv2
import numpy as np
from pydantic import Field

from sigframe import hookimpl
from sigframe.components import FrontierDetector
from sigframe.mapping import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from sigframe.registry import Params
from sigframe.types import Frontier, Pose2D


def information_gain(grid: OccupancyGrid, state: np.ndarray, points: np.ndarray, radius: float) -> np.ndarray:
    """Unknown area (m^2) in the square of half-side ``radius`` round each point: the gain G of a frontier."""
    unknown = (state == UNKNOWN).astype(np.float32)
    k = max(1, int(radius / grid.resolution))
    integral = cv2.integral(unknown)
    cells = grid.to_cell(points)
    r = np.clip(cells[:, 0], 0, grid.shape[0] - 1)
    c = np.clip(cells[:, 1], 0, grid.shape[1] - 1)
    r0, r1 = np.clip(r - k, 0, grid.shape[0]), np.clip(r + k + 1, 0, grid.shape[0])
    c0, c1 = np.clip(c - k, 0, grid.shape[1]), np.clip(c + k + 1, 0, grid.shape[1])
    total = integral[r1, c1] - integral[r0, c1] - integral[r1, c0] + integral[r0, c0]
    return total * grid.resolution**2


def camera_gain(
    grid: OccupancyGrid, state: np.ndarray, points: np.ndarray, hfov_deg: float, range_m: float, rays: int = 16
) -> np.ndarray:
    """Unknown area (m^2) that a camera at each point would see within ``range_m``, turned the way that sees
    most: the gain G "within the camera's FOV" of paper IV-C (the robot turns to look where it stands).

    Rays ``hfov_deg / rays`` apart all round stop at the first occupied cell (unknown space is taken to be
    free, as the paths planned through it take it); each unknown cell a ray crosses counts for its polar area
    r dr dtheta, and the gain is the best sum over ``rays`` neighbouring rays. A frontier opening onto a hall
    gains the whole wedge; one in a notch, or before a shop's mapped front with its unseen inside behind it,
    little.
    """
    res = grid.resolution
    around = max(rays, math.ceil(rays * 360.0 / hfov_deg))
    dtheta = 2 * math.pi / around
    angles = np.arange(around) * dtheta
    steps = np.arange(res / 2, range_m, res)
    offsets = steps[None, :, None] * np.stack([np.cos(angles), np.sin(angles)], axis=-1)[:, None, :]
    xy = points[:, None, None, :] + offsets[None]  # (points, rays, steps, 2)
    cells = grid.to_cell(xy.reshape(-1, 2))
    inside = grid.inside(cells)
    value = np.full(len(cells), UNKNOWN, state.dtype)  # beyond the grid: not mapped
    value[inside] = state[cells[inside, 0], cells[inside, 1]]
    value = value.reshape(xy.shape[:3])
    open_ = np.cumsum(value == OCCUPIED, axis=2) == 0  # before the first wall along the ray
    per_ray = np.sum(((value == UNKNOWN) & open_) * steps, axis=2) * (res * dtheta)  # (points, rays)
    wrapped = np.concatenate([per_ray, per_ray[:, : rays - 1]], axis=1)
    window = np.cumsum(np.pad(wrapped, ((0, 0), (1, 0))), axis=1)
    return (window[:, rays:] - window[:, :-rays]).max(axis=1)


class _GainParams(Params):
    gain: Literal["around", "camera"] = Field(
        "around",
        description="a frontier's information gain G: 'around', the unknown area in a square of half-side "
        "gain_radius_m round it; 'camera', the most unknown area a camera there would see, turned the best way, "
        "within gain_range_m (the robot's horizontal FOV; paper IV-C: 'the information gain within the camera's "
        "FOV'); with 'camera' set the planner's gain_norm_m2 to the wedge (pi hfov/360 gain_range_m^2)",
    )
    gain_radius_m: float = Field(3.0, gt=0, le=50)
    gain_range_m: float = Field(8.0, gt=0, le=100, description="how far the camera gain looks (m)")


class _GainedFrontiers(FrontierDetector):
    """Frontier detectors that score their frontiers by ``Params.gain`` (a :class:`_GainParams`)."""

    def __init__(self, params=None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        if self.params.gain == "camera" and robot is None:
            from sigframe.errors import ConfigError

            raise ConfigError(
                f"frontier detector {self.name!r}: gain 'camera' needs the robot's camera (build it with robot=...)"
            )

    def _gains(self, grid: OccupancyGrid, state: np.ndarray, points: np.ndarray) -> np.ndarray:
        p = self.params
        if p.gain == "around":
            return information_gain(grid, state, points, p.gain_radius_m)
        return camera_gain(grid, state, points, self.robot.intrinsics.hfov_deg, p.gain_range_m)


class GridFrontiers(_GainedFrontiers):
    """Frontier cells (free, next to unknown, away from obstacles) clustered by connectivity."""

    name: ClassVar[str] = "grid"

    class Params(_GainParams):
        min_cluster_cells: int = Field(8, ge=1, le=100_000)
        min_gain_m2: float = Field(
            1.0, ge=0, le=10_000, description="frontiers with less unknown area around are dropped"
        )
        clearance_m: float = Field(0.35, ge=0, le=5)

    def detect(self, grid: OccupancyGrid, pose: Pose2D) -> list[Frontier]:
        p = self.params
        grid = grid.crop(grid.known_window())
        state = grid.state()
        if state.size == 0:
            return []
        unknown = (state == UNKNOWN).astype(np.uint8)
        near_unknown = cv2.dilate(unknown, np.ones((3, 3), np.uint8)).astype(bool)
        occ = (state == OCCUPIED).astype(np.uint8)
        clear = cv2.distanceTransform(1 - occ, cv2.DIST_L2, 3) * grid.resolution >= p.clearance_m
        mask = ((state == FREE) & near_unknown & clear).astype(np.uint8)
        n, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
        out = []
        points = []
        ys, xs = np.nonzero(labels)
        lab = labels[ys, xs]
        order = np.argsort(lab, kind="stable")
        ys, xs, lab = ys[order], xs[order], lab[order]
        bounds = np.searchsorted(lab, np.arange(1, n + 1))
        for k in range(1, n):
            if stats[k, cv2.CC_STAT_AREA] < p.min_cluster_cells:
                continue
            rows, cols = ys[bounds[k - 1] : bounds[k]], xs[bounds[k - 1] : bounds[k]]
            cx, cy = centroids[k]
            j = int(np.argmin((cols - cx) ** 2 + (rows - cy) ** 2))  # the member cell nearest the centroid
            points.append(grid.to_world(np.array([[rows[j], cols[j]]]))[0])
        if not points:
            return []
        points = np.array(points)
        gains = self._gains(grid, state, points)
        for xy, g in zip(points, gains):
            if g >= p.min_gain_m2:
                out.append(Frontier((float(xy[0]), float(xy[1])), float(g)))
        return out


class RrtFrontiers(_GainedFrontiers):
    """RRT-based frontier detection (Umari & Mukhopadhyay, IROS 2017): a global and a local tree.

    Both trees grow in known free space; an edge that reaches unknown space
    marks a frontier point there. The global tree persists; the local tree is
    restarted at the robot whenever it finds a frontier. Stored frontiers are
    filtered every call: those no longer next to unknown space, or in occupied
    space, are dropped; close ones are merged.
    """

    name: ClassVar[str] = "rrt"

    class Params(_GainParams):
        global_eta_m: float = Field(3.0, gt=0, le=100, description="global tree growth step")
        local_eta_m: float = Field(1.0, gt=0, le=50, description="local tree growth step")
        iterations: int = Field(400, ge=10, le=1_000_000, description="samples per tree per call")
        local_radius_m: float = Field(12.0, gt=0, le=500)
        merge_radius_m: float = Field(1.5, gt=0, le=50)
        min_gain_m2: float = Field(1.0, ge=0, le=10_000)
        seed: int = Field(0, ge=0, le=2**32 - 1)

    def __init__(self, params=None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        self._rng = np.random.default_rng(self.params.seed)
        self._global: np.ndarray | None = None
        self._points: list[np.ndarray] = []

    def _grow(self, nodes: np.ndarray, state, grid, eta, lo, hi, iters):
        found = []
        nodes = list(nodes)
        for _ in range(iters):
            target = self._rng.uniform(lo, hi)
            arr = np.asarray(nodes)
            near = arr[int(np.argmin(np.sum((arr - target) ** 2, axis=1)))]
            d = target - near
            dist = float(np.linalg.norm(d))
            if dist < 1e-6:
                continue
            new = near + d / dist * min(eta, dist)
            verdict, at = _segment(grid, state, near, new)
            if verdict == "unknown":
                found.append(at)
            elif verdict == "free":
                nodes.append(new)
        return np.asarray(nodes), found

    def detect(self, grid: OccupancyGrid, pose: Pose2D) -> list[Frontier]:
        p = self.params
        grid = grid.crop(grid.known_window())
        state = grid.state()
        known = np.argwhere(state != UNKNOWN)
        if not len(known):
            return []
        lo = grid.to_world(known.min(axis=0)[None])[0] - 5.0
        hi = grid.to_world(known.max(axis=0)[None])[0] + 5.0
        robot = np.array([pose.x, pose.y])
        if self._global is None:
            self._global = robot[None]
        self._global, found_g = self._grow(self._global, state, grid, p.global_eta_m, lo, hi, p.iterations)
        _, found_l = self._grow(
            robot[None], state, grid, p.local_eta_m, robot - p.local_radius_m, robot + p.local_radius_m, p.iterations
        )
        self._points.extend(found_g + found_l)
        # filter: keep points still on a frontier, merge near ones
        kept: list[np.ndarray] = []
        for pt in self._points:
            cell = grid.to_cell(pt)[0]
            r, c = cell
            win = state[max(0, r - 3) : r + 4, max(0, c - 3) : c + 4]
            if not win.size or state[np.clip(r, 0, grid.shape[0] - 1), np.clip(c, 0, grid.shape[1] - 1)] == OCCUPIED:
                continue
            if not (win == UNKNOWN).any() or not (win == FREE).any():
                continue
            if all(np.linalg.norm(pt - q) > p.merge_radius_m for q in kept):
                kept.append(pt)
        self._points = kept
        if not kept:
            return []
        pts = np.asarray(kept)
        gains = self._gains(grid, state, pts)
        return [Frontier((float(x), float(y)), float(g)) for (x, y), g in zip(pts, gains) if g >= p.min_gain_m2]


def _segment(grid: OccupancyGrid, state: np.ndarray, a: np.ndarray, b: np.ndarray):
    """'occupied' if the segment hits an obstacle, 'unknown' (+ where) if it reaches unknown, else 'free'."""
    n = max(2, int(np.linalg.norm(b - a) / (grid.resolution * 0.7)) + 1)
    pts = a + (b - a) * np.linspace(0, 1, n)[:, None]
    cells = grid.to_cell(pts)
    inside = grid.inside(cells)
    if not inside.all():
        return "occupied", None
    vals = state[cells[:, 0], cells[:, 1]]
    for k, v in enumerate(vals):
        if v == OCCUPIED:
            return "occupied", None
        if v == UNKNOWN:
            return "unknown", pts[max(0, k - 1)]
    return "free", None


@hookimpl
def sigframe_register_components(registry) -> None:
    for cls in (GridFrontiers, RrtFrontiers):
        registry.add(cls)
