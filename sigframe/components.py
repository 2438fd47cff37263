"""The interface of each component kind. A plugin subclasses one of these.

Kinds whose interface is not listed here yet take :class:`~sigframe.registry.Component`
directly; their interface is added with their first implementation.
"""

from __future__ import annotations

import abc
from typing import ClassVar

from .registry import Component, Kind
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
