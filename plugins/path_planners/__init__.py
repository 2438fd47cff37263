"""Path planners on the occupancy grid (paper IV-C: Informed RRT* from OMPL) and grid A*."""

from __future__ import annotations

import gc
import logging
from typing import ClassVar

import numpy as np
from pydantic import Field

from sigframe import hookimpl
from sigframe.components import PathPlanner
from sigframe.mapping import FREE, OccupancyGrid, nearest_true_cell
from sigframe.registry import Params

log = logging.getLogger(__name__)


def _prepare(grid: OccupancyGrid, start, goal, robot_radius, allow_unknown, snap_m):
    """The known window of ``grid``, its wall distance, its traversable cells and the snapped start and goal."""
    window = grid.known_window(margin_cells=int(5 / grid.resolution))
    sub = grid.crop(window)
    wall_distance = sub.wall_distance()
    ok = sub.traversable(robot_radius, allow_unknown=allow_unknown, wall_distance=wall_distance)
    k = int(snap_m / grid.resolution)
    s = nearest_true_cell(ok, sub.to_cell(np.array(start))[0], k)
    g = nearest_true_cell(ok, sub.to_cell(np.array(goal))[0], k)
    return sub, wall_distance, ok, s, g


def _simplify(
    points: np.ndarray,
    ok: np.ndarray,
    sub: OccupancyGrid,
    stride: int = 5,
    window: int = 40,
    clearance: np.ndarray | None = None,
    wanted_m: float = 0.0,
) -> list[tuple[float, float]]:
    """Drop waypoints while the straight line between the kept ones stays traversable.

    The cell path is thinned to every ``stride``-th cell first, and each
    shortcut looks at most ``window`` thinned points ahead: linear, not
    quadratic, in the path length. With ``clearance`` (metres to the nearest
    wall, per cell), a shortcut must also keep ``wanted_m`` from walls, or as
    much as the stretch of path it replaces kept: the shortcut of a path laid
    down the middle of a corridor does not cut back to the wall.
    """
    points = np.vstack([points[::stride], points[-1:]])
    kept_m = None if clearance is None else clearance[tuple(sub.to_cell(points).T)]
    out = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = min(len(points) - 1, i + window)
        while j > i + 1 and not _line_ok(
            points[i], points[j], ok, sub, clearance, None if kept_m is None else min(wanted_m, kept_m[i : j + 1].min())
        ):
            j -= 1
        out.append(points[j])
        i = j
    return [(float(x), float(y)) for x, y in out]


def _line_ok(a, b, ok, sub, clearance=None, floor_m=None) -> bool:
    n = max(2, int(np.linalg.norm(b - a) / (sub.resolution * 0.5)))
    cells = sub.to_cell(a + (b - a) * np.linspace(0, 1, n)[:, None])
    inside = sub.inside(cells)
    if not inside.all() or not ok[cells[:, 0], cells[:, 1]].all():
        return False
    # a cell of slack: the sampled line and the thinned cell path meet the same wall a cell apart
    return clearance is None or bool(clearance[cells[:, 0], cells[:, 1]].min() >= floor_m - sub.resolution)


class GridAStar(PathPlanner):
    """Shortest path on the inflated grid (scikit-image minimum-cost path), then line-of-sight simplified.

    With ``clearance_m`` a free cell nearer a wall than the robot's radius plus ``clearance_m`` costs more, up
    to ``clearance_cost`` more at the wall, falling off quadratically (the inflation layer of ROS costmaps):
    paths keep to the middle of passages. Beyond the paper, for reading: a robot driving along a corridor's
    wall passes that wall's signs edge-on, and from its middle sees them 55-60 deg off their normal, which
    the facade-rectified views read; it also bumps and wedges less.
    """

    name: ClassVar[str] = "astar"

    class Params(Params):
        allow_unknown: bool = Field(True, description="plan through unknown cells (at extra cost)")
        unknown_cost: float = Field(3.0, ge=1, le=1000, description="cost of an unknown cell relative to a free one")
        snap_m: float = Field(
            1.5, ge=0, le=20, description="start/goal moved to the nearest traversable cell within this"
        )
        clearance_m: float = Field(
            0.0,
            ge=0,
            le=20,
            description="paths keep this far beyond the robot's radius from walls where the passage allows "
            "(0: shortest paths, along walls)",
        )
        clearance_cost: float = Field(
            3.0,
            ge=0,
            le=1000,
            description="extra cost of a cell at the robot's radius from a wall, relative to a "
            "free cell; it falls quadratically to 0 at clearance_m beyond",
        )

    def plan(self, grid, start, goal, robot_radius):
        from skimage.graph import MCP_Geometric

        p = self.params
        sub, wall_distance, ok, s, g = _prepare(grid, start, goal, robot_radius, p.allow_unknown, p.snap_m)
        if s is None or g is None:
            return None
        cost = np.where(ok, 1.0, np.inf)
        if p.allow_unknown:
            cost = np.where(ok & (sub.state() != FREE), p.unknown_cost, cost)
        clearance = None
        if p.clearance_m > 0:
            clearance = wall_distance
            near = np.clip((robot_radius + p.clearance_m - clearance) / p.clearance_m, 0.0, 1.0)
            cost = cost + p.clearance_cost * near**2
        mcp = MCP_Geometric(cost)
        costs, _ = mcp.find_costs([tuple(s)], [tuple(g)])
        if not np.isfinite(costs[g[0], g[1]]):
            return None
        cells = np.array(mcp.traceback(tuple(g)))
        pts = sub.to_world(cells)
        return _simplify(pts, ok, sub, clearance=clearance, wanted_m=robot_radius + p.clearance_m)


class OmplInformedRRTStar(PathPlanner):
    """Informed RRT* from OMPL (paper IV-C) in the plane, validity = one grid lookup per state.

    Runs for ``time_budget_s`` (the replanning rate bounds it); the solution is
    simplified by OMPL's path simplifier. OMPL objects are released after each
    call so the bindings stay quiet at exit.
    """

    name: ClassVar[str] = "ompl-informed-rrtstar"

    class Params(Params):
        time_budget_s: float = Field(0.15, gt=0, le=5.0, description="planning time per call")
        allow_unknown: bool = Field(True)
        snap_m: float = Field(1.5, ge=0, le=20)
        range_m: float = Field(0.0, ge=0, le=100, description="RRT* step; 0: OMPL's default")

    def plan(self, grid, start, goal, robot_radius):
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        ou.setLogLevel(ou.LOG_ERROR)
        p = self.params
        sub, _, ok, s, g = _prepare(grid, start, goal, robot_radius, p.allow_unknown, p.snap_m)
        if s is None or g is None:
            return None
        x0, y0 = sub.origin
        h, w = ok.shape
        res = sub.resolution

        def valid(state) -> bool:
            c = int((state[0] - x0) / res)
            r = int((state[1] - y0) / res)
            return 0 <= r < h and 0 <= c < w and bool(ok[r, c])

        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, x0)
        bounds.setHigh(0, x0 + w * res)
        bounds.setLow(1, y0)
        bounds.setHigh(1, y0 + h * res)
        space.setBounds(bounds)
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(valid)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(res / max(w * res, h * res) / 2)
        sw, gw = sub.to_world(np.array([s, g]))
        a, b = space.allocState(), space.allocState()
        a[0], a[1], b[0], b[1] = float(sw[0]), float(sw[1]), float(gw[0]), float(gw[1])
        ss.setStartAndGoalStates(a, b)
        planner = og.InformedRRTstar(si)
        if p.range_m > 0:
            planner.setRange(p.range_m)
        ss.setPlanner(planner)
        result = None
        try:
            solved = ss.solve(p.time_budget_s)
            if solved and ss.haveExactSolutionPath():
                path = ss.getSolutionPath()
                og.PathSimplifier(si).simplifyMax(path)
                result = [(float(path.getState(i)[0]), float(path.getState(i)[1])) for i in range(path.getStateCount())]
                del path
        finally:
            del planner, ss, si, space, bounds, a, b
            gc.collect()
        return result


@hookimpl
def sigframe_register_components(registry) -> None:
    for cls in (GridAStar, OmplInformedRRTStar):
        registry.add(cls)
