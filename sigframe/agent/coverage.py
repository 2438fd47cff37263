"""Which walls the camera has looked at: the evidence that a landmark is not where the venue map puts it.

Retiring the next landmark g (Eq. 3) needs more than "the robot was near":
its predicted place counts as seen once most of the walls around it (where a
sign would hang) have been in the camera's field of view within reading
distance. Seen wall cells are kept in world-anchored cell keys, so they
survive the occupancy grid growing. With ``max_incidence_deg`` a wall counts
as seen only from within that angle of its normal: a sign passed along a
corridor, seen edge-on, was not looked at (its text cannot be read there).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from ..mapping import OccupancyGrid
from ..types import CameraIntrinsics


class CameraCoverage:
    """Wall cells of the occupancy grid the camera has seen, each from within ``read_range_m`` (and, with
    ``max_incidence_deg``, from within that angle of the wall's normal)."""

    NORMAL_WINDOW_M = 0.5  # a wall's normal points to the free cells within this of it
    SEEN_SLACK_CELLS = 2  # a wall cell counts as seen when one this near is (rays a degree apart miss cells between)

    def __init__(self, read_range_m: float, ray_step_deg: float = 1.0, max_incidence_deg: float | None = None) -> None:
        self.read_range_m = read_range_m
        self.ray_step_deg = ray_step_deg
        self.max_incidence_deg = max_incidence_deg
        self._seen: set[tuple[int, int]] = set()  # (floor(y / res), floor(x / res)) of seen wall cells

    def __len__(self) -> int:
        return len(self._seen)

    def observe(self, grid: OccupancyGrid, world_T_camera: np.ndarray, intrinsics: CameraIntrinsics) -> None:
        """Cast rays across the camera's horizontal field of view; the first wall cell on each is seen.

        A ray stops at the first cell that is not known free: an occupied one
        is a wall the camera saw, an unknown one hides whatever is behind it.
        With ``max_incidence_deg``, the wall is seen only when the ray meets it
        within that angle of its normal (toward the free cells beside it).
        """
        R, origin = world_T_camera[:3, :3], world_T_camera[:3, 3]
        yaw = math.atan2(R[1, 2], R[0, 2])  # the optical axis (camera z) on the floor plane
        half = math.radians(intrinsics.hfov_deg) / 2
        rays = max(2, int(math.ceil(2 * half / math.radians(self.ray_step_deg))) + 1)
        angles = yaw + np.linspace(-half, half, rays)
        steps = np.arange(grid.resolution, self.read_range_m, grid.resolution * 0.7)
        xy = origin[:2] + steps[None, :, None] * np.stack([np.cos(angles), np.sin(angles)], axis=1)[:, None, :]
        cells = grid.to_cell(xy.reshape(-1, 2)).reshape(rays, len(steps), 2)
        inside = grid.inside(cells.reshape(-1, 2)).reshape(rays, len(steps))
        rows, cols = np.clip(cells[..., 0], 0, grid.shape[0] - 1), np.clip(cells[..., 1], 0, grid.shape[1] - 1)
        value = np.where(inside, grid.log_odds[rows, cols], 0.0)
        stops = value > grid.free_below  # occupied or unknown: the ray ends here
        first = np.argmax(stops, axis=1)
        hit = stops[np.arange(rays), first] & (value[np.arange(rays), first] >= grid.occupied_above)
        for r in np.flatnonzero(hit):
            if self.max_incidence_deg is None or self._head_on(grid, cells[r, first[r]], angles[r]):
                self._seen.add(self._key(grid, xy[r, first[r]]))

    def _head_on(self, grid: OccupancyGrid, cell: np.ndarray, ray_angle: float) -> bool:
        """Whether a ray along ``ray_angle`` meets the wall at ``cell`` within max_incidence_deg of its normal."""
        normal = grid.toward_free(cell, self.NORMAL_WINDOW_M)
        if normal is None:
            return False
        toward_camera = -np.array([math.cos(ray_angle), math.sin(ray_angle)])
        return float(normal @ toward_camera) >= math.cos(math.radians(self.max_incidence_deg))

    def seen_share(self, grid: OccupancyGrid, xy, radius_m: float) -> tuple[int, float]:
        """Wall cells of the grid within ``radius_m`` of ``xy``, and the share of them the camera has seen.

        Walls seen count with their neighbours (rays a degree apart miss cells
        between them at range): a wall cell is seen when one within two cells is.
        """
        walls = grid.occupied_within(xy, radius_m)
        if not len(walls):
            return 0, 0.0
        seen, near = 0, range(-self.SEEN_SLACK_CELLS, self.SEEN_SLACK_CELLS + 1)
        for x, y in grid.to_world(walls):
            key = self._key(grid, (x, y))
            seen += any((key[0] + dr, key[1] + dc) in self._seen for dr in near for dc in near)
        return len(walls), seen / len(walls)

    def unseen_frontage(self, grid: OccupancyGrid, window: tuple[slice, slice] | None = None) -> np.ndarray:
        """(N, 2) (row, col) of the wall cells beside free space (where a sign would face the robot) that the
        camera has not seen, in ``window`` of the grid (default: the known window); seen cells count with
        their neighbours, as in :meth:`seen_share`."""
        rs, cs = window if window is not None else grid.known_window(margin_cells=1)
        lo = grid.log_odds[rs, cs]
        if lo.size == 0:
            return np.zeros((0, 2), np.int64)
        frontage = (lo >= grid.occupied_above) & ndimage.binary_dilation(lo <= grid.free_below)
        seen = np.zeros(lo.shape, bool)
        if self._seen:
            keys = np.array(list(self._seen), float)  # (row, col) of world-anchored cells
            cells = grid.to_cell((keys[:, ::-1] + 0.5) * grid.resolution) - (rs.start, cs.start)
            ok = (cells[:, 0] >= 0) & (cells[:, 0] < lo.shape[0]) & (cells[:, 1] >= 0) & (cells[:, 1] < lo.shape[1])
            seen[cells[ok, 0], cells[ok, 1]] = True
            side = 2 * self.SEEN_SLACK_CELLS + 1
            seen = ndimage.binary_dilation(seen, np.ones((side, side), bool))
        rows, cols = np.nonzero(frontage & ~seen)
        return np.stack([rows + rs.start, cols + cs.start], axis=1)

    @staticmethod
    def _key(grid: OccupancyGrid, xy) -> tuple[int, int]:
        return (int(math.floor(xy[1] / grid.resolution)), int(math.floor(xy[0] / grid.resolution)))
