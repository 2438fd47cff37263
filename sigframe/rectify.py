"""Facade-rectified views: reading the signs a forward camera passes edge-on (beyond the paper, IV-B).

A camera of 70 deg looking along a corridor sees the signs on its side walls
only from 55 deg or more off their normal, sheared and squeezed, and a
scene-text spotter reads few of them (``sigframe bench misses`` counts them as
"far or askew"). Shop signs hang on vertical walls with level baselines, so the
RGB-D frame itself says how to undo that: :func:`wall_planes` fits the
frame's vertical walls to its depth (RANSAC lines over the back-projected
points whose surface normal is level), and :func:`wall_view` warps the image
through the plane-induced homography into a view of the wall as seen head-on,
world up as image up. :func:`spot_with_wall_views` runs the spotter on those
views too and maps the regions it finds back into the camera image, so fusion
(Eq. 2) places them with the frame's depth as it does every other region.
Only walls seen more askew than ``min_incidence_deg`` get a view: nearer
head-on the camera's own image reads as well.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .types import Observation, TextRegion, quad_box


class WallViewParams(BaseModel):
    """Which walls of a frame get a rectified view, and at what resolution (``run.wall_views``)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    max_walls: int = Field(2, ge=1, le=8, description="walls rectified a frame, the ones with most points first")
    min_incidence_deg: float = Field(
        45.0, ge=0, lt=90, description="walls seen nearer their normal than this are left to the camera's view"
    )
    max_range_m: float = Field(10.0, gt=0, le=100, description="depth beyond this is not fitted (too noisy)")
    min_points: int = Field(
        150, ge=10, le=100000, description="a wall needs this many sampled depth points (at stride_px) on its plane"
    )
    inlier_m: float = Field(0.06, gt=0, le=1, description="a point this close to a wall's line lies on it")
    max_normal_z: float = Field(
        0.3, ge=0, le=1, description="points whose surface normal has a larger vertical part are floor or ceiling"
    )
    stride_px: int = Field(4, ge=1, le=32, description="depth sampled every this many pixels")
    max_side_px: int = Field(1024, ge=64, le=4096, description="a view's longer side, at most")


@dataclass(frozen=True)
class WallPlane:
    """A vertical wall of one frame: the line ``origin + u * along`` in the world's xy plane.

    ``normal`` points from the wall toward the camera, ``along`` to the right of someone facing the
    wall; ``u``/``z`` are the extents (m) of the depth points on it, ``distance_m`` their median
    range and ``incidence_deg`` the median angle between the camera's rays and the wall's normal.
    """

    origin: np.ndarray
    along: np.ndarray
    normal: np.ndarray
    u: tuple[float, float]
    z: tuple[float, float]
    distance_m: float
    incidence_deg: float
    points: int


def _surface_points(obs: Observation, p: WallViewParams) -> np.ndarray:
    """World points (N, 3) of the depth image, sampled every ``stride_px``, on vertical surfaces."""
    K, s = obs.intrinsics, p.stride_px
    depth = obs.depth[::s, ::s]
    ii, jj = np.mgrid[0 : obs.depth.shape[0] : s, 0 : obs.depth.shape[1] : s]
    z = np.where(np.isfinite(depth) & (depth > 0) & (depth <= p.max_range_m), depth, np.nan)
    cam = np.stack([(jj - K.cx) / K.fx * z, (ii - K.cy) / K.fy * z, z], axis=-1)
    world = cam @ obs.world_T_camera[:3, :3].T + obs.world_T_camera[:3, 3]
    # the surface normal from the neighbouring samples: a wall's is level, the floor's and ceiling's upright
    du, dv = world[1:-1, 2:] - world[1:-1, :-2], world[2:, 1:-1] - world[:-2, 1:-1]
    normal = np.cross(du, dv)
    norm = np.linalg.norm(normal, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        level = np.abs(normal[..., 2]) / norm <= p.max_normal_z
    pts = world[1:-1, 1:-1][level & np.isfinite(norm) & (norm > 0)]
    return pts[np.isfinite(pts).all(axis=1)]


def wall_planes(obs: Observation, p: WallViewParams, seed: int = 0) -> list[WallPlane]:
    """The frame's vertical walls seen at least ``min_incidence_deg`` askew, the largest first."""
    if obs.depth is None:
        return []
    pts = _surface_points(obs, p)
    cam = obs.world_T_camera[:3, 3]
    rng = np.random.default_rng(seed)
    planes: list[WallPlane] = []
    for _ in range(2 * p.max_walls + 2):  # walls seen head-on are fitted, then passed over
        if len(planes) == p.max_walls or len(pts) < p.min_points:
            break
        inliers = ransac_line(pts[:, :2], p.inlier_m, 100, rng)
        if inliers is None or inliers.sum() < p.min_points:
            break
        on, pts = pts[inliers], pts[~inliers]
        plane = _plane(on, cam)
        if plane.incidence_deg >= p.min_incidence_deg:
            planes.append(plane)
    return planes


def ransac_line(
    xy: np.ndarray, threshold: float, max_trials: int, rng: np.random.Generator, chunk: int = 16
) -> np.ndarray | None:
    """The inliers (N,) of the best line through points ``xy`` (N, 2) by RANSAC, or None when none is found.

    The decisions of scikit-image's ``ransac(xy, LineModelND, min_samples=2, residual_threshold=threshold,
    max_trials=max_trials, rng=rng)``: the same pairs drawn from ``rng`` (left where that leaves it), the
    most inliers with ties to the least squared residual, and its early stop once the best line's inlier
    share makes an outlier-free pair certain in double precision. ``chunk`` pairs' lines are scored in one
    matrix product rather than one call each: it ran on every frame's depth and took a sixth of an episode."""
    n = len(xy)
    if n < 2:
        raise ValueError(f"a line needs 2 points, got {n}")
    # scikit-image draws the pair of trial k + 1 before scoring trial k: rng is left after one more draw than
    # the trials it ran, so each chunk's draws keep the generator's state before them to end where it ends
    states: list[dict] = []
    best, best_count, best_sum, trials, k = None, 0, math.inf, max_trials, 0
    while k < trials:
        lo = len(states)
        pairs = []
        for _ in range(min(chunk, max_trials - lo)):
            states.append(rng.bit_generator.state)
            pairs.append(rng.choice(n, 2, replace=False))
        counts, sums, _ = _score_lines(xy, np.array(pairs), threshold)
        while k < min(trials, len(states)):
            c, r2 = counts[k - lo], sums[k - lo]
            k += 1
            if c > best_count or (c == best_count and r2 < best_sum):
                best, best_count, best_sum = pairs[k - 1 - lo], int(c), float(r2)
                trials = min(trials, _trials_for_certainty(best_count, n))
                if best_sum <= 0:
                    trials = k
    if len(states) > k + 1:
        rng.bit_generator.state = states[k + 1]
    elif len(states) == k:
        rng.choice(n, 2, replace=False)
    if best is None or best_count == 0:
        return None
    return _score_lines(xy, best[None], threshold)[2][0]


def _score_lines(xy: np.ndarray, pairs: np.ndarray, threshold: float):
    """For the line through each pair of points (M, 2 indices): its inlier count, the sum of the squared
    distances of all points to it, and its inlier mask (M, N). Two equal points make no line: the
    distances are to the point (as LineModelND has it)."""
    a, b = xy[pairs[:, 0]], xy[pairs[:, 1]]
    direction = b - a
    norm = np.hypot(direction[:, 0], direction[:, 1])
    degenerate = norm == 0
    normal = np.stack([direction[:, 1], -direction[:, 0]], axis=1) / np.where(degenerate, 1, norm)[:, None]
    origin = (a + b) / 2
    distance = np.abs(xy @ normal.T - np.einsum("ij,ij->i", origin, normal))  # (N, M)
    for m in np.flatnonzero(degenerate):
        distance[:, m] = np.hypot(xy[:, 0] - origin[m, 0], xy[:, 1] - origin[m, 1])
    inliers = (distance < threshold).T
    return np.count_nonzero(inliers, axis=1), np.einsum("ij,ij->j", distance, distance), inliers


def _trials_for_certainty(inliers: int, n: int) -> int:
    """scikit-image's dynamic trial count for pairs at stop probability 1: the pairs it takes until an
    outlier-free one is certain to double precision."""
    eps = np.spacing(1)
    miss = min(max(1 - (inliers / n) ** 2, eps), 1 - eps)
    return math.ceil(math.log(eps) / math.log(miss))


def _plane(on: np.ndarray, cam: np.ndarray) -> WallPlane:
    """The wall through points ``on`` (N, 3), fitted by least squares, seen from ``cam``."""
    centre = on[:, :2].mean(axis=0)
    _, _, vt = np.linalg.svd(on[:, :2] - centre, full_matrices=False)
    normal = vt[1] if (cam[:2] - centre) @ vt[1] >= 0 else -vt[1]
    along = np.array([-normal[1], normal[0]])  # facing the wall (along -normal), the right-hand side
    u = (on[:, :2] - centre) @ along
    rays = on - cam
    ranges = np.linalg.norm(rays, axis=1)
    cos = np.abs(rays[:, :2] @ normal) / np.maximum(ranges, 1e-9)
    return WallPlane(
        centre,
        along,
        normal,
        (float(np.percentile(u, 1)), float(np.percentile(u, 99))),
        (float(np.percentile(on[:, 2], 1)), float(np.percentile(on[:, 2], 99))),
        float(np.median(ranges)),
        float(math.degrees(math.acos(np.clip(np.median(cos), 0, 1)))),
        len(on),
    )


def wall_view(obs: Observation, plane: WallPlane, max_side_px: int = 1024) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The image of ``plane`` as seen head-on, and the homographies (3, 3) from its pixels to the camera's
    and to the plane's (u, z) metres.

    Its scale keeps the camera's resolution at the wall's median distance (fx / distance px per
    metre), reduced if the view would be longer than ``max_side_px``.
    """
    K = obs.intrinsics
    (u0, u1), (z0, z1) = plane.u, plane.z
    scale = K.fx / max(plane.distance_m, 0.5)
    scale = min(scale, max_side_px / max(u1 - u0, z1 - z0, 1e-6))
    size = (max(1, round((u1 - u0) * scale)), max(1, round((z1 - z0) * scale)))
    camera_T_world = np.linalg.inv(obs.world_T_camera)
    R, t = camera_T_world[:3, :3], camera_T_world[:3, 3]
    along = np.array([plane.along[0], plane.along[1], 0.0])
    up = np.array([0.0, 0.0, 1.0])
    origin = np.array([plane.origin[0], plane.origin[1], 0.0])
    Kmat = np.array([[K.fx, 0, K.cx], [0, K.fy, K.cy], [0, 0, 1.0]])
    plane_to_image = Kmat @ np.column_stack([R @ along, R @ up, R @ origin + t])
    view_to_plane = np.array([[1 / scale, 0, u0], [0, -1 / scale, z1], [0, 0, 1.0]])  # view rows go down
    view_to_image = plane_to_image @ view_to_plane
    view = cv2.warpPerspective(
        obs.rgb, view_to_image, size, flags=cv2.WARP_INVERSE_MAP | cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT
    )
    return view, view_to_image, view_to_plane


def _overlap(a: TextRegion, b: TextRegion) -> float:
    """Intersection of the two regions' boxes over the smaller box."""
    ax0, ay0, ax1, ay1 = a.box
    bx0, by0, bx1, by1 = b.box
    inter = max(0.0, min(ax1, bx1) - max(ax0, bx0)) * max(0.0, min(ay1, by1) - max(ay0, by0))
    return inter / max(1e-6, min(a.area, b.area))


def _confident_chars(region: TextRegion) -> float:
    return len(region.text) * region.score


def _incidence_deg(plane: WallPlane, u: float, cam: np.ndarray) -> float:
    """The angle between the camera's ray to the point ``u`` along ``plane`` and the plane's normal."""
    ray = plane.origin + u * plane.along - cam[:2]
    return math.degrees(math.acos(min(1.0, abs(ray @ plane.normal) / max(float(np.linalg.norm(ray)), 1e-9))))


def spot_with_wall_views(spotter, obs: Observation, p: WallViewParams, overlap: float = 0.5) -> list[TextRegion]:
    """The spotter's regions of the camera image and of its askew walls' rectified views, in image pixels.

    A region of a view is kept where the camera saw it at least ``min_incidence_deg`` askew (nearer
    head-on the camera's image reads it as well); where it overlaps another region (``overlap`` of the
    smaller box), the one whose reading has more confident characters (length x confidence, as the
    arc reader judges) is kept: one sign seen twice would count twice in fusion, and a view that cuts
    a sign at its wall's end reads a confident fragment ("Briol" of "Briol House").
    """
    regions = list(spotter.spot(obs.rgb))
    if obs.depth is None:
        return regions
    H, W = obs.rgb.shape[:2]
    cam = obs.world_T_camera[:3, 3]
    for plane in wall_planes(obs, p):
        view, view_to_image, view_to_plane = wall_view(obs, plane, p.max_side_px)
        for region in spotter.spot(np.ascontiguousarray(view)):
            u = (view_to_plane @ np.array([*region.quad.mean(axis=0), 1.0]))[0]
            if _incidence_deg(plane, u, cam) < p.min_incidence_deg:
                continue
            quad = cv2.perspectiveTransform(region.quad.reshape(-1, 1, 2).astype(np.float64), view_to_image)
            quad = np.clip(quad.reshape(4, 2), [0, 0], [W - 1, H - 1]).astype(np.float32)
            x0, y0, x1, y1 = quad_box(quad)
            if x1 - x0 < 1 or y1 - y0 < 1:
                continue
            mapped = replace(region, quad=quad)
            rivals = [r for r in regions if _overlap(r, mapped) >= overlap]
            if all(_confident_chars(mapped) > _confident_chars(r) for r in rivals):
                regions = [r for r in regions if not any(r is q for q in rivals)] + [mapped]
    return regions
