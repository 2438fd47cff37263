"""Landmark routes on the venue map's topological graph (paper IV-A)."""

from __future__ import annotations

from typing import ClassVar

from pydantic import Field

from sigframe import hookimpl
from sigframe.components import RoutePlanner
from sigframe.registry import Params
from sigframe.venue.model import VenueMap
from sigframe.venue.topology import LandmarkRoute, build_topological_graph, plan_route


class TspRoute(RoutePlanner):
    """Topological graph (edge iff map distance < gamma_map) + TSP landmark route (paper IV-A).

    Isolated subgraphs are merged through their nearest nodes; the route is an
    open travelling-salesman path over the graph's shortest-path metric, solved
    with networkx (the paper's TSP solver) from the given start landmark.
    ``replan`` plans the rest of it again from each landmark found (beyond the
    paper).
    """

    name: ClassVar[str] = "tsp"

    class Params(Params):
        gamma_map: float = Field(
            150.0, gt=0, le=1e6, description="Table I gamma_map: edge threshold, in venue-map units (px)"
        )
        start: str | None = Field(None, description="start landmark (id or name); none: free ends")
        replan: bool = Field(
            False,
            description="the next landmark g is the first of the shortest open path from the last one found over "
            "those not found yet, planned again as they are found, not the next on the route planned offline: "
            "a robot that enters the route midway does not finish one end and then cross the venue to the other "
            "(beyond the paper; false: the paper's fixed route)",
        )

    def plan(self, venue: VenueMap, start: str | None = None, seed: int = 0) -> LandmarkRoute:
        graph = build_topological_graph(venue, self.params.gamma_map)
        start = start if start is not None else self.params.start
        start_id = venue.landmark(start).id if start is not None else None
        return plan_route(graph, start=start_id, seed=seed, replan=self.params.replan)


@hookimpl
def sigframe_register_components(registry) -> None:
    registry.add(TspRoute)
