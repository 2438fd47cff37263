"""Topological planning on venue maps (paper Sec. IV-A).

Nodes are the landmarks read off the venue map; an edge joins two landmarks
whose map distance is below gamma_map, and isolated subgraphs are merged through
their nearest nodes. A travelling-salesman route over that graph gives the
landmark route g_{1:K}; the h-hop neighbourhood NN(G, tau, h) restricts
recognition candidates (Eq. 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import networkx as nx
import numpy as np
from scipy.spatial.distance import cdist

from ..errors import VenueMapError
from .model import VenueMap


def build_topological_graph(venue: VenueMap, gamma_map: float) -> nx.Graph:
    """Graph of landmarks: edge iff map distance < gamma_map; components joined by nearest nodes.

    Edge attributes: ``weight`` (map distance) and ``joined`` (True for an edge
    added to merge two isolated subgraphs rather than by the threshold).
    """
    if not gamma_map > 0:
        raise VenueMapError(f"gamma_map must be > 0, got {gamma_map}")
    ids = [lm.id for lm in venue.landmarks]
    xy = np.array([lm.position for lm in venue.landmarks], dtype=float)
    dist = cdist(xy, xy)
    graph = nx.Graph(frame=venue.frame)
    for lm in venue.landmarks:
        graph.add_node(lm.id, name=lm.name, pos=lm.position)
    rows, cols = np.nonzero(np.triu(dist < gamma_map, k=1))
    for i, j in zip(rows, cols):
        graph.add_edge(ids[i], ids[j], weight=float(dist[i, j]), joined=False)
    # Merge isolated subgraphs: repeatedly join the closest pair of components
    # through their nearest nodes (Kruskal over components), so the result is
    # connected with the shortest added links.
    index = {n: k for k, n in enumerate(ids)}
    while nx.number_connected_components(graph) > 1:
        comps = [sorted(index[n] for n in c) for c in nx.connected_components(graph)]
        best = (math.inf, -1, -1)
        for a in range(len(comps)):
            for b in range(a + 1, len(comps)):
                sub = dist[np.ix_(comps[a], comps[b])]
                k = int(np.argmin(sub))
                d = float(sub.flat[k])
                if d < best[0]:
                    i, j = divmod(k, sub.shape[1])
                    best = (d, comps[a][i], comps[b][j])
        d, i, j = best
        graph.add_edge(ids[i], ids[j], weight=d, joined=True)
    return graph


def hop_neighbours(graph: nx.Graph, landmark_id: str, h: int) -> set[str]:
    """NN(G, tau, h): landmarks within h hops of ``landmark_id``, itself included."""
    if landmark_id not in graph:
        raise VenueMapError(f"landmark {landmark_id!r} is not in the topological graph")
    if h < 0:
        raise VenueMapError(f"h must be >= 0, got {h}")
    return set(nx.single_source_shortest_path_length(graph, landmark_id, cutoff=h))


@dataclass(frozen=True)
class LandmarkRoute:
    """The topological graph and the landmark route g_{1:K} planned on it."""

    graph: nx.Graph
    order: tuple[str, ...]  # landmark ids, g_1 first
    length: float  # summed shortest-path distance along the graph, map units
    start: str | None  # the landmark the route was forced to start from, if any

    def next_after(self, landmark_id: str, found: set[str] = frozenset()) -> str | None:
        """The first route landmark after ``landmark_id`` that is not yet ``found``."""
        if landmark_id not in self.order:
            raise VenueMapError(f"landmark {landmark_id!r} is not on the route")
        k = self.order.index(landmark_id)
        for candidate in self.order[k + 1 :] + self.order[:k]:
            if candidate not in found and candidate != landmark_id:
                return candidate
        return None


def plan_route(graph: nx.Graph, start: str | None = None, seed: int = 0) -> LandmarkRoute:
    """Open TSP path over all landmarks on the graph's shortest-path metric.

    With ``start`` the path begins there; without, its ends are free. A dummy
    node makes the open path a cycle: it is 0 away from ``start`` (or from every
    node) and a large constant away from the others, so the best cycle through it
    leaves from ``start``. networkx's simulated annealing (seeded, greedy
    initial tour) solves that cycle.
    """
    nodes = list(graph.nodes)
    if start is not None and start not in graph:
        raise VenueMapError(f"route start {start!r} is not a landmark id of the graph")
    if not nx.is_connected(graph):
        raise VenueMapError("the topological graph is not connected; build it with build_topological_graph")
    if len(nodes) == 1:
        return LandmarkRoute(graph, (nodes[0],), 0.0, start)
    spl = dict(nx.all_pairs_dijkstra_path_length(graph, weight="weight"))
    dummy = ("__route_dummy__",)
    complete = nx.Graph()
    for a_i, a in enumerate(nodes):
        for b in nodes[a_i + 1 :]:
            complete.add_edge(a, b, weight=spl[a][b])
    big = 10.0 * (sum(d for _, _, d in complete.edges(data="weight")) + 1.0)
    for n in nodes:
        complete.add_edge(dummy, n, weight=0.0 if (start is None or n == start) else big)
    if len(nodes) == 2:
        cycle = [dummy, *(nodes if start in (None, nodes[0]) else nodes[::-1]), dummy]
    else:
        cycle = nx.approximation.simulated_annealing_tsp(
            complete, "greedy", weight="weight", source=dummy, seed=seed
        )
    path = [n for n in cycle[1:-1]]
    if start is not None and path[0] != start:
        path.reverse()
    length = float(sum(spl[a][b] for a, b in zip(path, path[1:])))
    return LandmarkRoute(graph, tuple(path), length, start)
