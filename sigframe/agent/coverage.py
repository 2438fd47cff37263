"""Which walls the camera has looked at: the evidence that a landmark is not where the venue map puts it.

Retiring the next landmark g (Eq. 3) needs more than "the robot was near":
its predicted place counts as seen once most of the walls around it (where a
sign would hang) have been in the camera's field of view within reading
distance. Seen wall cells are kept in world-anchored cell keys, so they
survive the occupancy grid growing.
"""

from __future__ import annotations

import math

import numpy as np

from ..mapping import OccupancyGrid
from ..types import CameraIntrinsics


class CameraCoverage:
    """Wall cells of the occupancy grid the camera has seen, each from within ``read_range_m``."""

    def __init__(self, read_range_m: float, ray_step_deg: float = 1.0) -> None:
        self.read_range_m = read_range_m
        self.ray_step_deg = ray_step_deg
        self._seen: set[tuple[int, int]] = set()  # (floor(y / res), floor(x / res)) of seen wall cells

    def __len__(self) -> int:
        return len(self._seen)

    def observe(self, grid: OccupancyGrid, world_T_camera: np.ndarray, intrinsics: CameraIntrinsics) -> None:
        """Cast rays across the camera's horizontal field of view; the first wall cell on each is seen.

        A ray stops at the first cell that is not known free: an occupied one
        is a wall the camera saw, an unknown one hides whatever is behind it.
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
            self._seen.add(self._key(grid, xy[r, first[r]]))

    def seen_share(self, grid: OccupancyGrid, xy, radius_m: float) -> tuple[int, float]:
        """Wall cells of the grid within ``radius_m`` of ``xy``, and the share of them the camera has seen.

        Walls seen count with their neighbours (rays a degree apart miss cells
        between them at range): a wall cell is seen when one within two cells is.
        """
        walls = grid.occupied_within(xy, radius_m)
        if not len(walls):
            return 0, 0.0
        seen = 0
        for x, y in grid.to_world(walls):
            key = self._key(grid, (x, y))
            seen += any((key[0] + dr, key[1] + dc) in self._seen for dr in range(-2, 3) for dc in range(-2, 3))
        return len(walls), seen / len(walls)

    @staticmethod
    def _key(grid: OccupancyGrid, xy) -> tuple[int, int]:
        return (int(math.floor(xy[1] / grid.resolution)), int(math.floor(xy[0] / grid.resolution)))
