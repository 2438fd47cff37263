"""Occupancy mapping from LiDAR (paper V-A: dynamic points removed, 3D squeezed to a 2D grid)."""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np
from pydantic import Field

from sigframe import hookimpl
from sigframe.components import Mapper
from sigframe.mapping import OccupancyGrid
from sigframe.registry import Params
from sigframe.types import Observation


class LogOddsMapper(Mapper):
    """Log-odds 2D occupancy grid from 3D LiDAR (paper V-A, OctoMap squeezed to 2D).

    Points between ``z_min`` and ``z_max`` above the floor are obstacles; the
    floor and everything above the robot are ignored. Dynamic points
    (pedestrians) are removed by temporal consistency: an obstacle cell is
    integrated only when the previous scan also hit it (or a neighbour), since
    a walking person has moved on by then. Free space is carved along each
    azimuth up to its nearest obstacle.
    """

    name: ClassVar[str] = "occupancy"

    class Params(Params):
        resolution: float = Field(0.1, gt=0.01, le=1.0, description="cell size (m)")
        extent_m: float = Field(260.0, gt=10, le=5000, description="side of the square map around the start")
        grow_m: float = Field(
            60.0,
            ge=0,
            le=5000,
            description="when a scan reaches past the map's edge the map grows by at least this much on that side "
            "(a venue larger than extent_m, or a start near its end); 0: the map keeps its first extent",
        )
        z_min: float = Field(0.15, ge=-5, le=5, description="lowest obstacle height above the floor (m)")
        z_max: float = Field(2.0, ge=-5, le=20, description="highest obstacle height: the robot's clearance (m)")
        max_range_m: float = Field(25.0, gt=0, le=300, description="range used for mapping")
        l_free: float = Field(-0.4, ge=-10, lt=0, description="log-odds update of a free cell")
        l_occ: float = Field(0.85, gt=0, le=10, description="log-odds update of an occupied cell")
        l_min: float = Field(-2.0, ge=-50, lt=0)
        l_max: float = Field(3.5, gt=0, le=50)
        azimuth_bins: int = Field(720, ge=90, le=36_000)
        temporal_consistency: bool = Field(True, description="drop obstacle points the previous scan did not see")
        keep_walls_share: float = Field(
            0.0,
            ge=0,
            lt=1,
            description="in this last share of each ray before the obstacle it stops at, cells mapped occupied "
            "are not cleared: a ray that grazes a wall runs within a cell of it for its last metre or more and "
            "clears the wall's cells where the wall lies near a cell's edge, leaving a frontier along the wall "
            "that comes back after every pass (beyond the paper; 0: every cell before the return is cleared). "
            "Pedestrians mapped as static are still cleared by rays that end farther beyond them",
        )

    def __init__(self, params=None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        self._grid: OccupancyGrid | None = None
        self._prev_hits: np.ndarray | None = None
        self.dynamic_points_removed = 0

    @property
    def grid(self) -> OccupancyGrid:
        if self._grid is None:
            raise RuntimeError("no scan integrated yet")
        return self._grid

    def integrate(self, obs: Observation) -> None:
        p = self.params
        T = obs.world_T_lidar
        if self._grid is None:
            half = p.extent_m / 2
            x, y = T[0, 3], T[1, 3]
            self._grid = OccupancyGrid.empty((x - half, y - half, x + half, y + half), p.resolution)
            self._prev_hits = np.zeros((0, 2), np.int64)  # cells the previous scan hit
        if obs.lidar_points is None or not len(obs.lidar_points):
            return  # a dropout: nothing to integrate
        pts = obs.lidar_points.astype(np.float64)
        world = pts @ T[:3, :3].T + T[:3, 3]
        origin = T[:3, 3]
        floor_z = origin[2] - T[2, 3] + 0.0  # the LiDAR frame's floor is at z = 0 in world
        rel = world[:, :2] - origin[:2]
        dist = np.hypot(rel[:, 0], rel[:, 1])
        ok = np.isfinite(dist) & (dist > 0.2) & (dist < p.max_range_m)
        h = world[:, 2] - floor_z
        obstacle = ok & (h > p.z_min) & (h < p.z_max)
        ground = ok & (h <= p.z_min)
        az = ((np.arctan2(rel[:, 1], rel[:, 0]) + math.pi) / (2 * math.pi) * p.azimuth_bins).astype(
            int
        ) % p.azimuth_bins
        # carve: along each azimuth up to its nearest obstacle, else its farthest floor return
        reach = np.zeros(p.azimuth_bins)
        np.maximum.at(reach, az[ground], dist[ground])
        nearest = np.full(p.azimuth_bins, np.inf)
        np.minimum.at(nearest, az[obstacle], dist[obstacle])
        carve = np.where(np.isfinite(nearest), nearest - p.resolution, reach)
        angles = (np.arange(p.azimuth_bins) + 0.5) / p.azimuth_bins * 2 * math.pi - math.pi
        steps = np.arange(0, p.max_range_m, p.resolution * 0.7)
        A, S = np.meshgrid(angles, steps, indexing="ij")
        keep = S < carve[:, None]
        near_end = None  # the part of each ray near the obstacle it stops at: it clears no cell mapped occupied
        if p.keep_walls_share > 0:
            near_end = ((S >= (1.0 - p.keep_walls_share) * carve[:, None]) & np.isfinite(nearest)[:, None])[keep]
        fx = origin[0] + (S * np.cos(A))[keep]
        fy = origin[1] + (S * np.sin(A))[keep]
        # work in the window the scan can reach (the grid is hundreds of metres square: whole-grid
        # masks cost more than the scan itself)
        reach_cells = int(math.ceil(p.max_range_m / p.resolution)) + 2
        grid = self._grow_to_reach(origin[:2], reach_cells)
        oc = grid.to_cell(origin[None, :2])[0]
        r0, c0 = max(0, oc[0] - reach_cells), max(0, oc[1] - reach_cells)
        r1, c1 = min(grid.shape[0], oc[0] + reach_cells + 1), min(grid.shape[1], oc[1] + reach_cells + 1)
        hit_cells = grid.to_cell(world[obstacle, :2])
        hit_cells = hit_cells[grid.inside(hit_cells)] - (r0, c0)
        hits = np.zeros((r1 - r0, c1 - c0), bool)
        hits[hit_cells[:, 0], hit_cells[:, 1]] = True
        free_cells = grid.to_cell(np.stack([fx, fy], axis=1))
        inside = grid.inside(free_cells)
        free_cells = free_cells[inside]
        if near_end is not None:
            walls = grid.log_odds[free_cells[:, 0], free_cells[:, 1]] > 0
            free_cells = free_cells[~(near_end[inside] & walls)]
        free_cells = free_cells - (r0, c0)
        free_cells = free_cells[~hits[free_cells[:, 0], free_cells[:, 1]]]  # a cell hit now is not free
        self._update(free_cells + (r0, c0), p.l_free)
        if p.temporal_consistency:
            import cv2

            before = np.zeros_like(hits)
            prev = self._prev_hits - (r0, c0)
            prev = prev[
                (prev[:, 0] >= 0) & (prev[:, 0] < hits.shape[0]) & (prev[:, 1] >= 0) & (prev[:, 1] < hits.shape[1])
            ]
            before[prev[:, 0], prev[:, 1]] = True
            seen_before = cv2.dilate(before.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
            static = hits & seen_before
            self.dynamic_points_removed += int(hits.sum() - static.sum())
            self._prev_hits = np.argwhere(hits) + (r0, c0)
            hits = static
        self._update(np.argwhere(hits) + (r0, c0), p.l_occ)

    def _grow_to_reach(self, xy: np.ndarray, reach_cells: int) -> OccupancyGrid:
        """Pad the grid where the scan from ``xy`` would reach past its edge (by at least ``grow_m``)."""
        grid, step = self._grid, int(math.ceil(self.params.grow_m / self.params.resolution))
        if not step:
            return grid
        cell = grid.to_cell(xy[None])[0]
        rows, cols = grid.shape

        def pad(short: int) -> int:
            return max(step, short) if short > 0 else 0

        before = (pad(reach_cells - cell[0]), pad(reach_cells - cell[1]))
        after = (pad(cell[0] + reach_cells + 1 - rows), pad(cell[1] + reach_cells + 1 - cols))
        if any(before) or any(after):
            self._grid = grid.padded((before[0], after[0]), (before[1], after[1]))
            self._prev_hits = self._prev_hits + np.array(before)
        return self._grid

    def _update(self, cells: np.ndarray, value: float) -> None:
        grid = self._grid
        cells = cells[grid.inside(cells)]
        if not len(cells):
            return
        flat = np.unique(cells[:, 0] * grid.shape[1] + cells[:, 1])
        lo = grid.log_odds.reshape(-1)
        lo[flat] = np.clip(lo[flat] + value, self.params.l_min, self.params.l_max)
        grid.note_written(cells)


@hookimpl
def sigframe_register_components(registry) -> None:
    registry.add(LogOddsMapper)
