"""The interface of each component kind. A plugin subclasses one of these.

The registry refuses a class that does not subclass its kind's interface, that
leaves one of its abstract methods unimplemented, or whose ``Params`` does not
extend the interface's ``Params`` (``INTERFACES`` maps each kind to its class).
"""

from __future__ import annotations

import abc
from collections.abc import Collection, Sequence
from typing import ClassVar

import numpy as np
from pydantic import Field

from .alignment import Similarity2D
from .mapping import OccupancyGrid
from .registry import Component, Kind, Params
from .signage import Match, TextEvidence, TextInstance
from .truth import TruthProvider
from .types import Frontier, Goal, Observation, PathCommand, Pose2D, RobotSpec, TextRegion, VelocityCommand, Viewpoint
from .venue.model import VenueMap
from .venue.topology import LandmarkRoute


class VenueReader(Component, abc.ABC):
    """Reads a venue map M: landmark names and their map positions (paper Sec. III)."""

    kind: ClassVar[Kind] = Kind.VENUE

    @abc.abstractmethod
    def read(self) -> VenueMap:
        """The venue map; VenueMapError with the file and reason when it cannot."""


class RoutePlanner(Component, abc.ABC):
    """Builds the topological graph G and the landmark route g_{1:K} (paper IV-A)."""

    kind: ClassVar[Kind] = Kind.ROUTE

    @abc.abstractmethod
    def plan(self, venue: VenueMap, start: str | None = None, seed: int = 0) -> LandmarkRoute:
        """Graph and route over ``venue``'s landmarks, from ``start`` (id or name) if given."""


class Environment(Component, abc.ABC):
    """Where observations come from: the simulated mall, a recorded log, a live robot.

    The agent sees only :class:`~sigframe.types.Observation` objects, the venue
    map and the :class:`~sigframe.types.RobotSpec`, and sends velocity or path
    commands. An environment that knows the truth (a simulator, an annotated
    log) hands it out through :meth:`ground_truth`, for scoring only.
    """

    kind: ClassVar[Kind] = Kind.ENVIRONMENT

    @abc.abstractmethod
    def reset(self, seed: int = 0) -> Observation:
        """Start an episode at the configured start pose; the first observation."""

    @abc.abstractmethod
    def step(self, command: VelocityCommand | PathCommand, dt: float) -> Observation:
        """Apply ``command`` for ``dt`` seconds of simulated time; the next observation."""

    @property
    @abc.abstractmethod
    def time(self) -> float:
        """Simulated (or log) time of the last observation, seconds."""

    @abc.abstractmethod
    def venue_map(self) -> VenueMap:
        """The venue map the robot is given (non-metric, possibly distorted)."""

    @abc.abstractmethod
    def robot_spec(self) -> RobotSpec:
        """The robot's footprint, speed limits and sensor calibration (valid after :meth:`reset`)."""

    def ground_truth(self) -> TruthProvider | None:
        """The world's truth and the true pose, for scoring; None (the default) where there is none."""
        return None

    def exhausted(self) -> bool:
        """True once the last observation was the last there is (a log at its end); a simulator never is."""
        return False

    def episode_metrics(self) -> dict:
        """What the environment reports about the episode (a replay: frames used and dropped); merged into metrics."""
        return {}

    def set_pose(self, pose: Pose2D) -> Observation:
        """Teleport the robot (tools and tests); environments that cannot raise."""
        raise NotImplementedError(f"{type(self).__name__} cannot teleport the robot")

    def visible_signs(self, min_pixels: int = 1) -> dict[str, int]:
        """Sign id -> pixels it covers in the last camera frame (scoring only)."""
        raise NotImplementedError(f"{type(self).__name__} has no ground-truth visibility")

    def close(self) -> None:
        """Release renderers and other resources."""


class Spotter(Component, abc.ABC):
    """Scene-text spotter phi: text regions of an image and their latent features (paper IV-B)."""

    kind: ClassVar[Kind] = Kind.SPOTTER

    @abc.abstractmethod
    def spot(self, rgb: np.ndarray) -> list[TextRegion]:
        """Every text region of an RGB uint8 image; [] for an image with no text."""


class Generator(Component, abc.ABC):
    """Turns a landmark name into prior sign images o' (paper IV-B, offline stage)."""

    kind: ClassVar[Kind] = Kind.GENERATOR

    @abc.abstractmethod
    def generate(self, name: str) -> list[np.ndarray]:
        """Prior images (RGB uint8) showing ``name``; an error names what is missing."""


class Recognizer(Component, abc.ABC):
    """Text instance -> landmark name (paper IV-B, Eq. 1).

    ``prepare`` is the offline stage (prior pools from the venue's names);
    ``rank`` scores the candidates, restricted by the caller to NN(G, tau, h).
    A name is recognised when its score >= ``params.gamma_recall``.
    """

    kind: ClassVar[Kind] = Kind.RECOGNIZER

    class Params(Params):
        h: int = Field(1, ge=0, le=100, description="Table I h: hops from the last recognised landmark (Eq. 1)")
        gamma_recall: float = Field(0.3, ge=-1, le=1, description="paper V-B gamma_recall: minimum score")

    @abc.abstractmethod
    def prepare(self, names: Sequence[str], spotter: Spotter | None, generator: Generator | None) -> None:
        """Build whatever the candidate names need (priors, text embeddings)."""

    @abc.abstractmethod
    def rank(self, evidence: TextEvidence, candidates: Collection[str] | None = None) -> list[Match]:
        """Candidates by decreasing score (all prepared names when ``candidates`` is None)."""

    def recognise(self, evidence: TextEvidence, candidates: Collection[str] | None = None) -> Match | None:
        """The best match if it clears gamma_recall, else None."""
        ranked = self.rank(evidence, candidates)
        if ranked and ranked[0].score >= self.params.gamma_recall:
            return ranked[0]
        return None


class Fusion(Component, abc.ABC):
    """2D-to-3D text-instance fusion into the text bank B (paper IV-B, Eq. 2)."""

    kind: ClassVar[Kind] = Kind.FUSION

    @abc.abstractmethod
    def integrate(self, regions: Sequence[TextRegion], obs: Observation) -> list[TextInstance]:
        """Project this frame's regions to 3D, merge them into the bank; the instances they touched."""

    @property
    @abc.abstractmethod
    def instances(self) -> list[TextInstance]:
        """Every instance of the bank."""


class Mapper(Component, abc.ABC):
    """Builds the 2D occupancy grid from LiDAR (paper V-A: OctoMap squeezed to 2D)."""

    kind: ClassVar[Kind] = Kind.MAPPER

    @abc.abstractmethod
    def integrate(self, obs: Observation) -> None:
        """Add one scan (dynamic points removed first)."""

    @property
    @abc.abstractmethod
    def grid(self) -> OccupancyGrid:
        """The current occupancy grid."""


class FrontierDetector(Component, abc.ABC):
    """Frontier points of the map (paper IV-C: after Umari and Mukhopadhyay)."""

    kind: ClassVar[Kind] = Kind.FRONTIER_DETECTOR

    @abc.abstractmethod
    def detect(self, grid: OccupancyGrid, pose: Pose2D) -> list[Frontier]:
        """Current frontiers, stale ones filtered out."""


class Aligner(Component, abc.ABC):
    """Venue-map-to-world similarity transform from recognised landmarks (paper IV-C)."""

    kind: ClassVar[Kind] = Kind.ALIGNER

    @abc.abstractmethod
    def fit(
        self,
        map_xy: np.ndarray,
        world_xy: np.ndarray,
        all_map_xy: np.ndarray | None = None,
        observed_xy: np.ndarray | None = None,
    ) -> Similarity2D | None:
        """world ~ s R map + t from >= 2 recognised correspondences; None if degenerate.

        ``all_map_xy`` (every venue landmark) and ``observed_xy`` (every text
        instance seen, recognised or not) allow an ICP refinement."""


class Planner(Component, abc.ABC):
    """Next-best-pose selection among frontiers and viewpoints (paper IV-C, Eqs. 3-5)."""

    kind: ClassVar[Kind] = Kind.PLANNER

    @abc.abstractmethod
    def select(
        self,
        pose: Pose2D,
        frontiers: Sequence[Frontier],
        viewpoints: Sequence[Viewpoint],
        subgoal_xy: np.ndarray | None,
    ) -> Goal | None:
        """The candidate with the highest utility; None when there is none."""

    def select_under_uncertainty(
        self,
        pose: Pose2D,
        frontiers: Sequence[Frontier],
        viewpoints: Sequence[Viewpoint],
        subgoal_xy: np.ndarray | None,
        subgoal_std_m: float | None,
    ) -> Goal | None:
        """:meth:`select`, told how uncertain the subgoal is: the standard deviation (m) of where the aligned
        venue map puts it (None: no estimate). What the agent calls; the default ignores the uncertainty,
        so a planner that implements only :meth:`select` keeps working."""
        return self.select(pose, frontiers, viewpoints, subgoal_xy)

    def observe_map(self, grid: OccupancyGrid) -> None:
        """The occupancy grid as known at this replanning, told before :meth:`select_under_uncertainty`.

        Planners whose utilities read the map (distances along it) keep it; the default ignores it."""

    def progress_utility(self, metres: float) -> float:
        """Utility a goal has gained by the robot getting ``metres`` closer to it (goal commitment).

        Planners whose utilities carry a distance cost (-eta d in Eqs. 4-5)
        return that cost's share; the default, 0, credits no progress."""
        return 0.0


class PathPlanner(Component, abc.ABC):
    """Collision-free path on the occupancy grid (paper IV-C: Informed RRT*, OMPL)."""

    kind: ClassVar[Kind] = Kind.PATH_PLANNER

    @abc.abstractmethod
    def plan(
        self, grid: OccupancyGrid, start: tuple[float, float], goal: tuple[float, float], robot_radius: float
    ) -> list[tuple[float, float]] | None:
        """Waypoints from start to goal, or None when there is no path."""


INTERFACES: dict[Kind, type[Component]] = {
    Kind.VENUE: VenueReader,
    Kind.ROUTE: RoutePlanner,
    Kind.ENVIRONMENT: Environment,
    Kind.SPOTTER: Spotter,
    Kind.GENERATOR: Generator,
    Kind.RECOGNIZER: Recognizer,
    Kind.FUSION: Fusion,
    Kind.MAPPER: Mapper,
    Kind.FRONTIER_DETECTOR: FrontierDetector,
    Kind.ALIGNER: Aligner,
    Kind.PLANNER: Planner,
    Kind.PATH_PLANNER: PathPlanner,
}
