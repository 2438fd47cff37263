"""The 2D occupancy grid the planners share (paper V-A: the 3D map squeezed to 2D).

Cells hold log-odds; ``state()`` classifies them as free (0), occupied (1) or
unknown (-1). World (x, y) metres <-> cell (row, col): row = (y - y0) / res.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

FREE, OCCUPIED, UNKNOWN = 0, 1, -1


@dataclass
class OccupancyGrid:
    origin: tuple[float, float]  # world (x, y) of cell (0, 0)'s corner
    resolution: float
    log_odds: np.ndarray  # (rows, cols) float32
    free_below: float = -0.4
    occupied_above: float = 0.85
    # rows [r0, r1) x cols [c0, c1) holding every known cell, kept by a writer that calls
    # note_written (the mapper); None: known_window scans the grid
    known_box: tuple[int, int, int, int] | None = None

    @classmethod
    def empty(cls, bounds: tuple[float, float, float, float], resolution: float) -> OccupancyGrid:
        x0, y0, x1, y1 = bounds
        cols = int(math.ceil((x1 - x0) / resolution))
        rows = int(math.ceil((y1 - y0) / resolution))
        return cls((x0, y0), resolution, np.zeros((rows, cols), np.float32))

    @property
    def shape(self) -> tuple[int, int]:
        return self.log_odds.shape

    def to_cell(self, xy: np.ndarray) -> np.ndarray:
        """(N, 2) world points -> (N, 2) int (row, col); may fall outside the grid."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        col = np.floor((xy[:, 0] - self.origin[0]) / self.resolution).astype(np.int64)
        row = np.floor((xy[:, 1] - self.origin[1]) / self.resolution).astype(np.int64)
        return np.stack([row, col], axis=1)

    def to_world(self, cells: np.ndarray) -> np.ndarray:
        cells = np.atleast_2d(cells)
        x = self.origin[0] + (cells[:, 1] + 0.5) * self.resolution
        y = self.origin[1] + (cells[:, 0] + 0.5) * self.resolution
        return np.stack([x, y], axis=1)

    def inside(self, cells: np.ndarray) -> np.ndarray:
        r, c = cells[:, 0], cells[:, 1]
        return (r >= 0) & (r < self.shape[0]) & (c >= 0) & (c < self.shape[1])

    def state(self) -> np.ndarray:
        s = np.full(self.shape, UNKNOWN, np.int8)
        s[self.log_odds <= self.free_below] = FREE
        s[self.log_odds >= self.occupied_above] = OCCUPIED
        return s

    def state_at(self, xy) -> int:
        cell = self.to_cell(np.asarray(xy))[0]
        if not self.inside(cell[None])[0]:
            return UNKNOWN
        v = self.log_odds[cell[0], cell[1]]
        return FREE if v <= self.free_below else OCCUPIED if v >= self.occupied_above else UNKNOWN

    def traversable(
        self, robot_radius: float, allow_unknown: bool = False, wall_distance: np.ndarray | None = None
    ) -> np.ndarray:
        """Cells whose centre is at least ``robot_radius`` from every occupied cell.

        ``wall_distance``: this grid's :meth:`wall_distance`, when the caller has it already.
        """
        s = self.state()
        dist = self.wall_distance() if wall_distance is None else wall_distance
        return (dist >= robot_radius) & ((s == FREE) | (allow_unknown & (s == UNKNOWN)))

    def wall_distance(self) -> np.ndarray:
        """Metres from each cell's centre to the nearest occupied cell's (0 on occupied cells)."""
        import cv2

        blocked = (self.log_odds >= self.occupied_above).astype(np.uint8)
        return cv2.distanceTransform(1 - blocked, cv2.DIST_L2, 5) * self.resolution

    def window_around(self, xy, radius_m: float) -> tuple[slice, slice]:
        """Row and column slices of the square of cells within ``radius_m`` of the world point ``xy``."""
        r, c = self.to_cell(np.asarray(xy, float)[:2][None])[0]
        k = int(math.ceil(radius_m / self.resolution))
        return slice(max(0, r - k), max(0, r + k + 1)), slice(max(0, c - k), max(0, c + k + 1))

    def occupied_within(self, xy, radius_m: float) -> np.ndarray:
        """(N, 2) (row, col) of the occupied cells within ``radius_m`` of the world point ``xy``."""
        rs, cs = self.window_around(xy, radius_m)
        rows, cols = np.nonzero(self.log_odds[rs, cs] >= self.occupied_above)
        cells = np.stack([rows + rs.start, cols + cs.start], axis=1)
        centre, k = self.to_cell(np.asarray(xy, float)[:2][None])[0], int(math.ceil(radius_m / self.resolution))
        return cells[np.sum((cells - centre) ** 2, axis=1) <= k * k]

    def nearest_frontage(self, xy, radius_m: float) -> tuple[np.ndarray, float] | None:
        """The world point of the occupied cell beside a free one (a wall the robot can face) nearest to ``xy``
        within ``radius_m``, and its distance (m); None when no such wall is mapped there."""
        from scipy import ndimage

        rs, cs = self.window_around(xy, radius_m)
        lo = self.log_odds[rs, cs]
        frontage = (lo >= self.occupied_above) & ndimage.binary_dilation(lo <= self.free_below, np.ones((3, 3), bool))
        centre = self.to_cell(np.asarray(xy, float)[:2][None])[0] - (rs.start, cs.start)
        k = int(math.ceil(radius_m / self.resolution))
        cell = nearest_true_cell(frontage, centre, k)
        if cell is None:
            return None
        world = self.to_world((cell + (rs.start, cs.start))[None])[0]
        d = float(np.linalg.norm(world - np.asarray(xy, float)[:2]))
        return (world, d) if d <= radius_m else None

    def coarse(self, k: int, rows: slice, cols: slice) -> tuple[np.ndarray, np.ndarray, tuple[int, int]]:
        """The grid in cells of k x k fine cells over ``rows`` x ``cols`` (:meth:`coarse_walls`): a coarse cell
        is a wall where any of its cells is occupied, free where one is free and none occupied, unknown
        otherwise. Returns the wall and free masks and the fine (row, col) of coarse cell (0, 0)."""
        wall, corner = self.coarse_walls(k, rows, cols)
        free, _ = self._coarse_any(lambda lo: lo <= self.free_below, k, rows, cols)
        return wall, free & ~wall, corner

    def coarse_walls(self, k: int, rows: slice, cols: slice) -> tuple[np.ndarray, tuple[int, int]]:
        """Cells of k x k fine cells over ``rows`` x ``cols`` (fine cell slices, which may reach beyond the grid,
        where every cell is unknown), widened to multiples of k from cell (0, 0): True where any of a coarse
        cell's cells is occupied, so a gap in a wall narrower than k cells is closed. Returns the mask and the
        fine (row, col) of coarse cell (0, 0)."""
        return self._coarse_any(lambda lo: lo >= self.occupied_above, k, rows, cols)

    def _coarse_any(
        self, test: Callable[[np.ndarray], np.ndarray], k: int, rows: slice, cols: slice
    ) -> tuple[np.ndarray, tuple[int, int]]:
        """Whether ``test`` of the log-odds holds for any cell of each k x k coarse cell over ``rows`` x ``cols``
        (beyond the grid: for none), and the fine (row, col) of coarse cell (0, 0)."""
        r0, c0 = (rows.start // k) * k, (cols.start // k) * k
        r1, c1 = -(-rows.stop // k) * k, -(-cols.stop // k) * k
        out = np.zeros((r1 - r0, c1 - c0), bool)
        gr0, gc0 = max(0, r0), max(0, c0)
        gr1, gc1 = min(self.shape[0], r1), min(self.shape[1], c1)
        if gr1 > gr0 and gc1 > gc0:
            out[gr0 - r0 : gr1 - r0, gc0 - c0 : gc1 - c0] = test(self.log_odds[gr0:gr1, gc0:gc1])
        return out.reshape((r1 - r0) // k, k, (c1 - c0) // k, k).any(axis=(1, 3)), (r0, c0)

    def unknown_region(self, xy, gap_m: float = 1.0) -> tuple[np.ndarray, np.ndarray, tuple[int, int], int] | None:
        """The unknown space round the world point ``xy``: on :meth:`coarse` cells of ``gap_m`` over the known
        window, the unknown cells 4-connected to ``xy``'s (a point beyond the window is in its unknown rim).
        Returns that region's mask, the free mask, the fine (row, col) of coarse cell (0, 0) and the cells per
        side k; None when nothing is mapped or ``xy``'s coarse cell is free or a wall."""
        from scipy import ndimage

        k = max(1, int(round(gap_m / self.resolution)))
        rs, cs = self.known_window(2 * k)
        if rs.stop <= rs.start or cs.stop <= cs.start:
            return None
        wall, free, corner = self.coarse(k, rs, cs)
        unknown = ~wall & ~free
        r, c = self._coarse_cells(np.asarray(xy, float)[:2][None], corner, k, unknown.shape)[0]
        if not unknown[r, c]:
            return None
        labels, _ = ndimage.label(unknown)
        return labels == labels[r, c], free, corner, k

    def _coarse_cells(self, points: np.ndarray, corner: tuple[int, int], k: int, shape) -> np.ndarray:
        """(N, 2) world points -> (row, col) of their coarse cells, clipped to ``shape`` (beyond is its rim)."""
        return np.clip((self.to_cell(points) - corner) // k, 0, np.array(shape) - 1)

    def walled_in(self, xy, ways_in=None, gap_m: float = 1.0) -> bool:
        """Whether the unknown space round the world point ``xy`` (:meth:`unknown_region`) is walled off from
        the mapped free space: no way leads into it, that is no free cell borders it or, given ``ways_in``
        ((N, 2) world points: the planner's frontiers), none of those lies within two coarse cells of it. A
        free cell beside unknown is not always a way in: a facade seen along its length but not yet mapped as
        wall leaves the block behind it bordering free space, and no frontier is made there. The inside of a
        shop's block whose facades are mapped is walled in; unexplored space that a frontier leads into is
        not, nor is a point in free space or on a wall, nor anything where nothing is mapped."""
        from scipy import ndimage

        found = self.unknown_region(xy, gap_m)
        if found is None:
            return False
        region, free, corner, k = found
        if ways_in is None:
            return not bool((ndimage.binary_dilation(region) & free).any())
        near = ndimage.binary_dilation(region, np.ones((3, 3), bool), iterations=2)
        cells = self._coarse_cells(np.asarray(ways_in, float).reshape(-1, 2), corner, k, region.shape)
        return not bool(near[cells[:, 0], cells[:, 1]].any())

    def toward_free(self, cell, radius_m: float = 0.5) -> np.ndarray | None:
        """World (x, y) direction from ``cell`` (row, col) to the mean of the free cells within ``radius_m``
        (a wall's outward normal, roughly); None when none is free or they balance out."""
        k = max(1, int(round(radius_m / self.resolution)))
        r, c = int(cell[0]), int(cell[1])
        r0, c0 = max(0, r - k), max(0, c - k)
        rows, cols = np.nonzero(self.log_odds[r0 : r + k + 1, c0 : c + k + 1] <= self.free_below)
        if not len(rows):
            return None
        v = np.array([np.mean(cols + c0) - c, np.mean(rows + r0) - r], float)
        n = float(np.linalg.norm(v))
        return v / n if n > 1e-9 else None

    def clearance_after(self, xy, headings: np.ndarray, distance_m: float) -> np.ndarray:
        """For each world heading (rad), the distance (m) to the nearest occupied cell from the point
        ``distance_m`` along it from ``xy``; 0 where the straight line there crosses an occupied cell or leaves
        the grid. Unknown counts as not occupied."""
        rs, cs = self.window_around(xy, distance_m + 1.0)
        window = self.crop((rs, cs))
        dist = window.wall_distance()
        steps = np.append(np.arange(0.0, distance_m, self.resolution / 2), distance_m)
        dirs = np.stack([np.cos(headings), np.sin(headings)], axis=1)
        pts = np.asarray(xy, float)[:2] + steps[None, :, None] * dirs[:, None, :]  # (headings, steps, 2)
        cells = self.to_cell(pts.reshape(-1, 2)) - (rs.start, cs.start)
        ok = window.inside(cells)
        d = np.zeros(len(cells))
        d[ok] = dist[cells[ok, 0], cells[ok, 1]]
        d = d.reshape(len(headings), len(steps))
        return np.where(d.min(axis=1) > 0, d[:, -1], 0.0)

    def note_written(self, cells: np.ndarray) -> None:
        """Grow ``known_box`` over (N, 2) cells just written, so known_window need not scan the grid."""
        if not len(cells):
            return
        lo, hi = cells.min(axis=0), cells.max(axis=0) + 1
        if self.known_box is not None:
            r0, r1, c0, c1 = self.known_box
            lo, hi = np.minimum(lo, (r0, c0)), np.maximum(hi, (r1, c1))
        self.known_box = (int(lo[0]), int(hi[0]), int(lo[1]), int(hi[1]))

    def known_window(self, margin_cells: int = 10) -> tuple[slice, slice]:
        """Row and column slices around every known cell: work there, not on the whole grid."""
        if self.known_box is not None:
            r0, r1, c0, c1 = self.known_box
        else:
            known = np.abs(self.log_odds) > 1e-6
            rows = np.flatnonzero(known.any(axis=1))
            cols = np.flatnonzero(known.any(axis=0))
            if not len(rows):
                return slice(0, 0), slice(0, 0)
            r0, r1, c0, c1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
        r0, r1 = max(0, r0 - margin_cells), min(self.shape[0], r1 + margin_cells)
        c0, c1 = max(0, c0 - margin_cells), min(self.shape[1], c1 + margin_cells)
        return slice(r0, r1), slice(c0, c1)

    def padded(self, rows: tuple[int, int], cols: tuple[int, int]) -> OccupancyGrid:
        """The grid with ``rows`` (below, above) and ``cols`` (left, right) unknown cells added on its sides:
        a map that outgrows its first extent keeps every cell at its world position."""
        (rb, ra), (cb, ca) = rows, cols
        box = self.known_box
        if box is not None:
            box = (box[0] + rb, box[1] + rb, box[2] + cb, box[3] + cb)
        origin = (self.origin[0] - cb * self.resolution, self.origin[1] - rb * self.resolution)
        log_odds = np.pad(self.log_odds, ((rb, ra), (cb, ca)))
        return OccupancyGrid(origin, self.resolution, log_odds, self.free_below, self.occupied_above, box)

    def crop(self, window: tuple[slice, slice]) -> OccupancyGrid:
        """A view of the grid inside ``window`` (shares memory), with its own origin."""
        rs, cs = window
        origin = (self.origin[0] + cs.start * self.resolution, self.origin[1] + rs.start * self.resolution)
        return OccupancyGrid(origin, self.resolution, self.log_odds[rs, cs], self.free_below, self.occupied_above)


def nearest_true_cell(mask: np.ndarray, cell, radius_cells: int) -> np.ndarray | None:
    """The ``mask`` cell nearest to ``cell`` (row, col) within ``radius_cells``; None if there is none."""
    r, c = int(cell[0]), int(cell[1])
    r0, r1 = max(0, r - radius_cells), min(mask.shape[0], r + radius_cells + 1)
    c0, c1 = max(0, c - radius_cells), min(mask.shape[1], c + radius_cells + 1)
    ys, xs = np.nonzero(mask[r0:r1, c0:c1])
    if not len(ys):
        return None
    k = int(np.argmin((ys + r0 - r) ** 2 + (xs + c0 - c) ** 2))
    return np.array([ys[k] + r0, xs[k] + c0])
