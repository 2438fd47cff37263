"""Next-best-pose planners (paper IV-C, Eqs. 3-5; Table I) and the RRT-exploration baseline."""

from __future__ import annotations

import math
from typing import ClassVar, Literal

import numpy as np
from pydantic import ConfigDict, Field

from sigframe import hookimpl
from sigframe.components import Planner
from sigframe.mapping import OccupancyGrid
from sigframe.registry import Params
from sigframe.types import Frontier, Goal, Viewpoint

from .geodesic import GeodesicProgress


def directional_heuristic(p: np.ndarray, f: np.ndarray, g: np.ndarray) -> float:
    """h(f) = (p - f).(p - g) / (|p - f| |p - g|): cosine between the ways to f and to g (Eq. 3)."""
    a, b = p - f, p - g
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na < 1e-9 or nb < 1e-9:
        return 0.0
    return float(a @ b) / (na * nb)


def hysteresis(d: float, mu_gain: float, mu_radius: float) -> float:
    """mu(p, f) for a candidate d metres from the robot: mu_gain within mu_radius, else 1 (Umari's hysteresis
    gain)."""
    return mu_gain if d <= mu_radius else 1.0


class TableIParams(Params):
    eta: float = Field(0.1, ge=0, le=100, description="Table I eta: weight of the navigation cost")
    lambda_: float = Field(5.0, ge=0, alias="lambda", le=1000, description="Table I lambda: weight of the heuristic")
    mu_gain: float = Field(5.0, ge=1, le=100, description="Table I mu_gain: hysteresis gain")
    mu_radius: float = Field(10.0, ge=0, le=1000, description="Table I mu_radius (m)")
    gain_norm_m2: float = Field(28.3, gt=0, le=10_000, description="information gain that counts as 1 (a 3 m disc)")

    model_config = ConfigDict(**Params.model_config, populate_by_name=True)


class _DistanceCostPlanner(Planner):
    """Planners whose utilities carry Table I's -eta d navigation cost."""

    def progress_utility(self, metres: float) -> float:
        return self.params.eta * metres


class SignageAwarePlanner(_DistanceCostPlanner):
    """Venue-map-guided exploration-exploitation (paper IV-C, Eqs. 3-5; Table I defaults).

    U_f = lambda mu(p, f) h(f) - eta d(p, f) toward the back-projected next route
    landmark; before two landmarks are found (no subgoal), and within
    ``near_subgoal_m`` of the subgoal, h is replaced by the normalised
    information gain G. With ``subgoal_uncertainty``, h is blended with G by
    how well the alignment pins g down; with ``direction: geodesic``, h is
    measured along the map as known (:mod:`.geodesic`). U_v = beta s_v - eta d(p, v) for
    viewpoints. With ``navigation_cost: map``, d (and mu's radius test) is the way
    along the map as known, not the straight line. The candidate of highest
    utility U (Eq. 5) is the next best pose.
    """

    name: ClassVar[str] = "signage-aware"

    class Params(TableIParams):
        beta: float = Field(9.0, ge=0, le=1000, description="Table I beta: exploration-exploitation balance")
        near_subgoal_m: float = Field(
            0.0,
            ge=0,
            le=1000,
            description="within this of the predicted landmark, score frontiers by information gain "
            "instead of its direction (beyond the paper; 0, the default: Eq. 3 everywhere)",
        )
        viewpoint_hysteresis: bool = Field(
            False,
            description="give viewpoints the hysteresis gain mu(p, v) that near frontiers get, so beta trades a "
            "near sign candidate against a near frontier on one scale (beyond the paper; false: Eq. 4 as written)",
        )
        subgoal_uncertainty: bool = Field(
            False,
            description="weigh Eq. 3's direction by how well the aligned venue map pins g down: h(f) becomes "
            "w h(f) + (1 - w) G(f), w = d^2 / (d^2 + sigma^2) (d: robot to g, sigma: g's standard deviation, "
            "about the bearing error's tangent), so a loose alignment steers by information gain and a tight one "
            "by the venue map (beyond the paper; false: Eq. 3 as written)",
        )
        direction: Literal["straight", "geodesic"] = Field(
            "straight",
            description="how Eq. 3's h(f) measures going toward g: 'straight', the cosine between the straight "
            "ways to f and to g (the paper); 'geodesic', the share of the way to f that shortens the way to g "
            "along the map as known, unknown space counted free (beyond the paper: a corridor toward g that "
            "ends at a wall no longer leads there)",
        )
        navigation_cost: Literal["straight", "map"] = Field(
            "straight",
            description="how Eqs. 3-4's navigation cost d(p, f) and the hysteresis radius are measured: "
            "'straight', the straight line (the paper, after Umari's RRT exploration); 'map', the way along the "
            "map as known, unknown space counted free and a mapped wall crossed as geodesic_wall_m (beyond the "
            "paper: a frontier behind a wall is not near, and its hysteresis gain does not pull the robot round "
            "the block to it)",
        )
        geodesic_cell_m: float = Field(
            1.0,
            gt=0,
            le=5,
            description="cell of the coarse grid the geodesic direction and the map's navigation cost are "
            "measured on (m)",
        )
        geodesic_wall_m: float = Field(
            50.0,
            ge=0,
            le=10_000,
            description="what crossing a mapped wall counts as in the geodesic direction (m): g, a shop's place, "
            "is often inside a block whose facade is mapped",
        )

    _grid: OccupancyGrid | None = None

    def observe_map(self, grid: OccupancyGrid) -> None:
        self._grid = grid

    def direction_weight(self, p: np.ndarray, subgoal: np.ndarray | None, subgoal_std: float | None) -> float:
        """How much of a frontier's drive is Eq. 3's direction toward g (the rest: information gain)."""
        q = self.params
        if subgoal is None:
            return 0.0
        d = float(np.linalg.norm(p - subgoal))
        if d <= q.near_subgoal_m:
            return 0.0
        if not q.subgoal_uncertainty or subgoal_std is None:
            return 1.0
        return d * d / (d * d + subgoal_std * subgoal_std) if d > 0 else 0.0

    def frontier_utility(
        self,
        p: np.ndarray,
        f: Frontier,
        subgoal: np.ndarray | None,
        subgoal_std: float | None = None,
        toward_subgoal: GeodesicProgress | None = None,
        along_map: GeodesicProgress | None = None,
    ) -> float:
        """Eq. 3 for one frontier; ``toward_subgoal`` measures h along the map (``direction: geodesic``),
        ``along_map`` the navigation cost (``navigation_cost: map``)."""
        q = self.params
        fx = np.asarray(f.xy)
        w = self.direction_weight(p, subgoal, subgoal_std)
        drive = (1.0 - w) * min(1.0, f.gain / q.gain_norm_m2)
        if w > 0:
            h = toward_subgoal(fx) if toward_subgoal is not None else directional_heuristic(p, fx, subgoal)
            drive += w * h
        d = _distance(p, fx, along_map)
        return q.lambda_ * hysteresis(d, q.mu_gain, q.mu_radius) * drive - q.eta * d

    def viewpoint_utility(self, p: np.ndarray, v: Viewpoint, along_map: GeodesicProgress | None = None) -> float:
        q = self.params
        d = _distance(p, np.array([v.pose.x, v.pose.y]), along_map)
        gain = hysteresis(d, q.mu_gain, q.mu_radius) if q.viewpoint_hysteresis else 1.0
        return q.beta * gain * v.score - q.eta * d

    def select(self, pose, frontiers, viewpoints, subgoal_xy):
        return self.select_under_uncertainty(pose, frontiers, viewpoints, subgoal_xy, None)

    def select_under_uncertainty(self, pose, frontiers, viewpoints, subgoal_xy, subgoal_std_m):
        p = np.array([pose.x, pose.y])
        toward = self._geodesic_progress(p, subgoal_xy) if frontiers else None
        along = self._map_distances(p, toward) if frontiers or viewpoints else None
        best: Goal | None = None
        for f in frontiers:
            u = self.frontier_utility(p, f, subgoal_xy, subgoal_std_m, toward, along)
            if best is None or u > best.utility:
                best = Goal(f.xy, None, "frontier", u)
        for v in viewpoints:
            u = self.viewpoint_utility(p, v, along)
            if best is None or u > best.utility:
                best = Goal((v.pose.x, v.pose.y), v.pose.yaw, "viewpoint", u, v.instance_id)
        return best

    def _geodesic_progress(self, p: np.ndarray, subgoal: np.ndarray | None) -> GeodesicProgress | None:
        """The geodesic h of this replanning, or None for the straight cosine (not asked for, no g, or no map
        told yet)."""
        if self.params.direction != "geodesic" or subgoal is None or self._grid is None:
            return None
        return GeodesicProgress(self._grid, p, subgoal, self.params.geodesic_cell_m, self.params.geodesic_wall_m)

    def _map_distances(self, p: np.ndarray, toward: GeodesicProgress | None) -> GeodesicProgress | None:
        """The field D_p of this replanning for ``navigation_cost: map`` (the geodesic direction's, when it has
        one), or None for straight-line costs."""
        if self.params.navigation_cost != "map" or self._grid is None:
            return None
        if toward is not None:
            return toward
        return GeodesicProgress(self._grid, p, None, self.params.geodesic_cell_m, self.params.geodesic_wall_m)


def _distance(p: np.ndarray, x: np.ndarray, along_map: GeodesicProgress | None) -> float:
    """d(p, x): along the map when a field is given, else the straight line."""
    return along_map.from_robot(x) if along_map is not None else float(np.linalg.norm(p - x))


class RrtExplorationPlanner(_DistanceCostPlanner):
    """The paper's baseline (Umari & Mukhopadhyay): frontier utility with information gain, no venue map.

    U_f = lambda mu(p, f) G(f) - eta d(p, f); the same signage understanding
    runs, but viewpoints and the venue map do not steer the robot.
    """

    name: ClassVar[str] = "rrt-exploration"

    class Params(TableIParams):
        beta: float = Field(9.0, ge=0, le=1000, description="unused: kept so configs can switch planners")

    def select(self, pose, frontiers, viewpoints, subgoal_xy):
        q = self.params
        p = np.array([pose.x, pose.y])
        best = None
        for f in frontiers:
            fx = np.asarray(f.xy)
            d = float(np.linalg.norm(p - fx))
            u = q.lambda_ * hysteresis(d, q.mu_gain, q.mu_radius) * min(1.0, f.gain / q.gain_norm_m2) - q.eta * d
            if best is None or u > best.utility:
                best = Goal(f.xy, None, "frontier", u)
        return best


class NearestFrontierPlanner(Planner):
    """Classic nearest-frontier exploration (Yamauchi 1997): the closest frontier, nothing else."""

    name: ClassVar[str] = "nearest-frontier"

    class Params(Params):
        pass

    def progress_utility(self, metres: float) -> float:
        return metres  # its utility is minus the distance

    def select(self, pose, frontiers, viewpoints, subgoal_xy):
        if not frontiers:
            return None
        f = min(frontiers, key=lambda f: math.hypot(f.xy[0] - pose.x, f.xy[1] - pose.y))
        return Goal(f.xy, None, "frontier", -math.hypot(f.xy[0] - pose.x, f.xy[1] - pose.y))


@hookimpl
def sigframe_register_components(registry) -> None:
    for cls in (SignageAwarePlanner, RrtExplorationPlanner, NearestFrontierPlanner):
        registry.add(cls)
