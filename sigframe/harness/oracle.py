"""The oracle tour (issue: the limit of Table III): a lower bound on the time to see every sign.

The oracle knows the floor plan and where every sign is. From the robot's
start it drives the shortest tour through one viewpoint per landmark (a pose
``view_distance_m`` in front of the landmark's sign) on the true free space,
shrunk by the robot's radius, at a constant speed. Turning and reading take no
time, so no explorer can reach its last sign sooner.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import networkx as nx
import numpy as np

from ..errors import InputError
from ..mapping import FREE, nearest_true_cell
from ..truth import WorldTruth
from ..types import Pose2D
from ..venue.topology import plan_route


@dataclass(frozen=True)
class OracleTour:
    order: tuple[str, ...]  # landmark names in visiting order
    length_m: float
    speed_mps: float
    viewpoints: dict[str, tuple[float, float]] = field(default_factory=dict)
    unreachable: tuple[str, ...] = ()  # landmarks with no reachable viewpoint (left out of the tour)

    @property
    def time_s(self) -> float:
        return self.length_m / self.speed_mps

    def as_dict(self) -> dict:
        return {
            "order": list(self.order),
            "length_m": round(self.length_m, 2),
            "time_s": round(self.time_s, 2),
            "speed_mps": self.speed_mps,
            "unreachable": list(self.unreachable),
            "viewpoints": {k: [round(x, 2), round(y, 2)] for k, (x, y) in self.viewpoints.items()},
        }


def free_space(truth: WorldTruth, resolution: float, robot_radius: float):
    """Traversable cells of the true floor plan: walkable minus holes, shops and walls, eroded by ``robot_radius``.

    Returns the boolean grid (rows = y) and its origin (x0, y0) in metres.
    """
    rings = [np.asarray(r, float) for r in truth.walkable]
    if not rings:
        raise InputError(f"{truth.name}: the world truth has no walkable polygon")
    pts = np.vstack(rings)
    x0, y0 = pts.min(axis=0) - 1.0
    x1, y1 = pts.max(axis=0) + 1.0
    shape = (int(math.ceil((y1 - y0) / resolution)), int(math.ceil((x1 - x0) / resolution)))

    def cells(ring) -> np.ndarray:
        xy = (np.asarray(ring, float) - (x0, y0)) / resolution
        return np.round(xy).astype(np.int32).reshape(-1, 1, 2)

    walk = np.zeros(shape, np.uint8)
    cv2.fillPoly(walk, [cells(r) for r in truth.walkable], 1)
    if truth.holes:
        cv2.fillPoly(walk, [cells(r) for r in truth.holes], 0)
    if truth.shops:
        cv2.fillPoly(walk, [cells(s.polygon) for s in truth.shops], 0)
    for a, b in truth.walls:
        cv2.line(walk, tuple(cells([a])[0, 0]), tuple(cells([b])[0, 0]), 0, thickness=max(1, int(0.2 / resolution)))
    clearance = cv2.distanceTransform(walk, cv2.DIST_L2, 5) * resolution
    return clearance > robot_radius, (float(x0), float(y0))


def oracle_tour(
    truth: WorldTruth,
    start: Pose2D,
    names,
    speed_mps: float = 0.8,
    view_distance_m: float = 3.0,
    robot_radius_m: float = 0.3,
    resolution: float = 0.1,
) -> OracleTour:
    """Shortest tour from ``start`` through one viewpoint of each landmark in ``names`` (exact up to 15)."""
    from skimage.graph import MCP_Geometric

    if speed_mps <= 0:
        raise InputError(f"oracle speed must be positive, got {speed_mps}")
    ok, (x0, y0) = free_space(truth, resolution, robot_radius_m)

    def to_cell(x, y):
        return int(round((y - y0) / resolution)), int(round((x - x0) / resolution))

    def snap(x, y, radius_m=1.0):
        cell = nearest_true_cell(ok, to_cell(x, y), int(radius_m / resolution))
        return None if cell is None else (int(cell[0]), int(cell[1]))

    start_cell = snap(start.x, start.y)
    if start_cell is None:
        raise InputError(f"{truth.name}: the start ({start.x:.2f}, {start.y:.2f}) is not in the free space")
    wanted = set(names)
    nodes: dict[str, tuple[int, int]] = {"__start__": start_cell}
    viewpoints, unreachable = {}, []
    mcp = MCP_Geometric(np.where(ok, 1.0, np.inf))
    reach, _ = mcp.find_costs([start_cell])
    for shop in truth.shops:
        if shop.name not in wanted or shop.name in viewpoints:
            continue
        best = None
        for sign in (s for s in truth.landmark_signs if s.shop_id == shop.id):
            for d in (view_distance_m, view_distance_m - 1.0, view_distance_m + 1.0, 1.5):
                pose = sign.viewing_pose(d)
                cell = snap(pose.x, pose.y, 0.5)
                if cell is not None and np.isfinite(reach[cell]) and (best is None or reach[cell] < reach[best]):
                    best = cell
                    break
        if best is None:
            unreachable.append(shop.name)
            continue
        nodes[shop.name] = best
        viewpoints[shop.name] = (x0 + best[1] * resolution, y0 + best[0] * resolution)
    keys = list(nodes)
    graph = nx.Graph()
    for k in keys:
        graph.add_node(k, name=k)
    for i, a in enumerate(keys[:-1]):
        costs = reach if a == "__start__" else mcp.find_costs([nodes[a]])[0]
        for b in keys[i + 1 :]:
            graph.add_edge(a, b, weight=float(costs[nodes[b]]) * resolution)
    route = plan_route(graph, start="__start__")
    return OracleTour(
        tuple(k for k in route.order if k != "__start__"),
        route.length,
        speed_mps,
        viewpoints,
        tuple(sorted(unreachable)),
    )


def explored_fraction(truth: WorldTruth, grid) -> float:
    """Share of the true walkable floor (shops and walls excluded) that the occupancy grid knows as free."""
    res = grid.resolution
    ok, (x0, y0) = free_space(truth, res, 0.0)
    rows, cols = np.nonzero(ok)
    if not len(rows):
        return 0.0
    xy = np.stack([x0 + (cols + 0.5) * res, y0 + (rows + 0.5) * res], axis=1)
    cells = grid.to_cell(xy)
    inside = grid.inside(cells)
    state = grid.state()
    known = np.zeros(len(xy), bool)
    known[inside] = state[cells[inside, 0], cells[inside, 1]] == FREE
    return float(known.mean())
