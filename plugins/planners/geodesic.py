"""Eq. 3's direction toward g measured along the map as known, not in a straight line.

The paper's heuristic h(f) is the cosine between the ways from the robot p to
a frontier f and to the next landmark g: the share of a step toward f that is
a step toward g, as the crow flies. In a mall the crow's way to g crosses shop
blocks, so the frontier straight ahead of g can be a dead end (a corridor that
runs toward g and stops at a wall). :class:`GeodesicProgress` asks the same
question along the map: with D_g the shortest distance to g through the map
(unknown space counted free: optimistic, as frontier exploration is; a wall
crossed counts as ``wall_m`` metres, since g is a shop's place on the venue
map, often inside the block whose facade is already mapped, and a crossing
may be a door the map has not opened yet) and D_p the same distance from the
robot,

    h_geo(f) = (D_g(p) - D_g(f)) / D_p(f)  in [-1, 1],

1 when f lies on a shortest way to g, -1 when going to f takes the robot
straight away from it. Both fields come from one Dijkstra-like wavefront each
(scikit-image's minimum-cost-path), on a coarse copy of the grid in which a
cell is a wall when any of its fine cells is occupied.

D_p alone is also the navigation cost along the map (``navigation_cost: map``):
a frontier a few metres away as the crow flies but behind a wall is as far as
the way around it.
"""

from __future__ import annotations

import math

import numpy as np
from skimage.graph import MCP_Geometric

from sigframe.mapping import OccupancyGrid


class GeodesicProgress:
    """h_geo(f) and D_p for one replanning: the map, the robot p and the subgoal g (None: D_p only), read once."""

    def __init__(
        self,
        grid: OccupancyGrid,
        p: np.ndarray,
        g: np.ndarray | None,
        cell_m: float = 1.0,
        wall_m: float = 50.0,
        margin_m: float = 10.0,
        max_cells: int = 250_000,
    ) -> None:
        self.p = np.asarray(p, float)[:2]
        self.g = None if g is None else np.asarray(g, float)[:2]
        box = self._window(grid, margin_m)
        area = (box[2] - box[0]) * (box[3] - box[1])
        cell_m = max(cell_m, math.sqrt(area / max_cells))  # a venue of kilometres: coarser, not slower
        k = max(1, int(round(cell_m / grid.resolution)))
        self.cell_m = k * grid.resolution
        blocked, self.origin = _coarse_walls(grid, k, box)
        # MCP charges a step the mean of its two cells' costs: crossing a one-cell wall costs about wall_m
        costs = np.where(blocked, max(1.0, wall_m / self.cell_m), 1.0)
        self.shape, self._blocked = blocked.shape, blocked
        self.to_p = _wavefront(costs, self._cell(self.p)) * self.cell_m
        if self.g is not None:
            self.to_g = _wavefront(costs, self._cell(self.g)) * self.cell_m
            self.d_g_at_p = self._value(self.to_g, self.p)

    def __call__(self, f: np.ndarray) -> float:
        """h_geo(f); 0 (neither toward g nor away) for a frontier in the robot's own cell."""
        if self.g is None:
            raise ValueError("GeodesicProgress was built without a subgoal g: it measures D_p only (from_robot)")
        to_f = self._value(self.to_p, f)
        if to_f < 1e-9:
            return 0.0
        return float(np.clip((self.d_g_at_p - self._value(self.to_g, f)) / to_f, -1.0, 1.0))

    def from_robot(self, xy: np.ndarray) -> float:
        """D_p(xy): the way from the robot to ``xy`` along the map as known (m), never less than the straight
        line (the coarse cells can make it shorter by up to a cell's diagonal)."""
        xy = np.asarray(xy, float)[:2]
        return max(self._value(self.to_p, xy), float(np.linalg.norm(xy - self.p)))

    # ------------------------------------------------------------ the coarse grid

    def _window(self, grid: OccupancyGrid, margin_m: float) -> tuple[float, float, float, float]:
        """World box over every known cell, p and g, with a margin: the field need not see the rest."""
        rs, cs = grid.known_window(0)
        x0 = grid.origin[0] + cs.start * grid.resolution
        y0 = grid.origin[1] + rs.start * grid.resolution
        x1 = grid.origin[0] + cs.stop * grid.resolution
        y1 = grid.origin[1] + rs.stop * grid.resolution
        points = [self.p] if self.g is None else [self.p, self.g]
        xs = [q[0] for q in points] + ([x0, x1] if cs.stop > cs.start else [])
        ys = [q[1] for q in points] + ([y0, y1] if rs.stop > rs.start else [])
        return min(xs) - margin_m, min(ys) - margin_m, max(xs) + margin_m, max(ys) + margin_m

    def _cell(self, xy: np.ndarray) -> tuple[int, int]:
        c = int(math.floor((xy[0] - self.origin[0]) / self.cell_m))
        r = int(math.floor((xy[1] - self.origin[1]) / self.cell_m))
        return min(max(r, 0), self.shape[0] - 1), min(max(c, 0), self.shape[1] - 1)

    def _value(self, field: np.ndarray, xy: np.ndarray) -> float:
        """The field at ``xy``'s coarse cell, or, when that cell is a wall (a frontier or the robot beside a
        wall shares its coarse cell), the least of its open 3x3 neighbours: never a wall's own value, which
        may come from its other side."""
        r, c = self._cell(np.asarray(xy, float))
        if not self._blocked[r, c]:
            return float(field[r, c])
        window = (slice(max(0, r - 1), r + 2), slice(max(0, c - 1), c + 2))
        values = np.where(self._blocked[window], np.inf, field[window])
        return float(values.min()) if np.isfinite(values).any() else float(field[r, c])


def _coarse_walls(
    grid: OccupancyGrid, k: int, box: tuple[float, float, float, float]
) -> tuple[np.ndarray, tuple[float, float]]:
    """Coarse cells of k x k fine cells over the world ``box``: True where any fine cell is occupied
    (OccupancyGrid.coarse_walls; outside the grid every cell is unknown, so open). Returns the mask and its origin
    (world x, y)."""
    x0, y0, x1, y1 = box
    cols = slice(
        math.floor((x0 - grid.origin[0]) / grid.resolution), math.ceil((x1 - grid.origin[0]) / grid.resolution)
    )
    rows = slice(
        math.floor((y0 - grid.origin[1]) / grid.resolution), math.ceil((y1 - grid.origin[1]) / grid.resolution)
    )
    walls, (r0, c0) = grid.coarse_walls(k, rows, cols)
    return walls, (grid.origin[0] + c0 * grid.resolution, grid.origin[1] + r0 * grid.resolution)


def _wavefront(costs: np.ndarray, source: tuple[int, int]) -> np.ndarray:
    """Least 8-connected cost (in cells) from ``source`` to every cell."""
    cumulative, _ = MCP_Geometric(costs, fully_connected=True).find_costs([source])
    return cumulative
