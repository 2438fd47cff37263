"""The interface of each component kind. A plugin subclasses one of these.

Kinds whose interface is not listed here yet take :class:`~sigframe.registry.Component`
directly; their interface is added with their first implementation.
"""

from __future__ import annotations

import abc
from typing import ClassVar

from .registry import Component, Kind
from .truth import WorldTruth
from .types import Observation, PathCommand, Pose2D, VelocityCommand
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

    The pipeline sees only :class:`~sigframe.types.Observation` objects and sends
    velocity or path commands; :meth:`truth` and :meth:`visible_signs` exist for
    scoring and must never feed perception or planning.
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
    def truth(self) -> WorldTruth:
        """Ground-truth floor plan, shops and signs (scoring only)."""

    @abc.abstractmethod
    def true_pose(self) -> Pose2D:
        """Ground-truth base pose now (scoring only)."""

    def set_pose(self, pose: Pose2D) -> Observation:
        """Teleport the robot (tools and tests); environments that cannot raise."""
        raise NotImplementedError(f"{type(self).__name__} cannot teleport the robot")

    def visible_signs(self, min_pixels: int = 1) -> dict[str, int]:
        """Sign id -> pixels it covers in the last camera frame (scoring only)."""
        raise NotImplementedError(f"{type(self).__name__} has no ground-truth visibility")

    def close(self) -> None:
        """Release renderers and other resources."""
