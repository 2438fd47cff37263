"""Topological planning on venue maps (paper Sec. IV-A).

Nodes are the landmarks read off the venue map; an edge joins two landmarks
whose map distance is below gamma_map, and isolated subgraphs are merged through
their nearest nodes. A travelling-salesman route over that graph gives the
landmark route g_{1:K}; the h-hop neighbourhood NN(G, tau, h) restricts
recognition candidates (Eq. 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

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
    # next_after plans the rest of the route again from the landmark just found (beyond the paper)
    replan: bool = False
    seed: int = 0  # of the annealing beyond EXACT_ROUTE_MAX_LANDMARKS, for the replanned rest too
    path_lengths: dict | None = field(default=None, compare=False, repr=False)  # the graph's metric, if known
    _rest: dict = field(default_factory=dict, compare=False, repr=False)  # (landmark, found) -> the next one

    def next_after(self, landmark_id: str, found: set[str] = frozenset()) -> str | None:
        """The landmark to look for after ``landmark_id``, skipping the ``found`` ones: the next one on the
        route, or, with ``replan``, the first of the shortest open path from ``landmark_id`` over the rest
        (a robot that enters the route midway need not finish one end before crossing to the other)."""
        if landmark_id not in self.order:
            raise VenueMapError(f"landmark {landmark_id!r} is not on the route")
        if self.replan:
            return self._first_of_rest(landmark_id, frozenset(found))
        k = self.order.index(landmark_id)
        for candidate in self.order[k + 1 :] + self.order[:k]:
            if candidate not in found and candidate != landmark_id:
                return candidate
        return None

    def next_from(self, first_legs: dict[str, float]) -> str | None:
        """The first landmark of the shortest open path over the landmarks of ``first_legs`` that starts
        somewhere off the route (the robot's place on the map) with a leg of ``first_legs[x]`` map units to
        landmark x; the rest of the path is on the graph's metric. None when ``first_legs`` is empty."""
        rest = [n for n in self.order if n in first_legs]
        if unknown := sorted(set(first_legs) - set(rest)):
            raise VenueMapError(f"landmarks {unknown} are not on the route")
        if not rest:
            return None
        spl = self._path_lengths
        dist = np.zeros((len(rest) + 1, len(rest) + 1))
        dist[0, 1:] = dist[1:, 0] = [first_legs[n] for n in rest]
        dist[1:, 1:] = [[spl[a][b] for b in rest] for a in rest]
        return rest[_open_path(dist, 0, self.seed)[1] - 1]

    def _first_of_rest(self, landmark_id: str, found: frozenset[str]) -> str | None:
        key = (landmark_id, found)
        if key not in self._rest:  # the open path from landmark_id: its first legs are its graph distances
            legs = self._path_lengths[landmark_id]
            self._rest[key] = self.next_from({n: legs[n] for n in self.order if n not in found and n != landmark_id})
        return self._rest[key]

    @cached_property
    def _path_lengths(self) -> dict[str, dict[str, float]]:
        if self.path_lengths is not None:
            return self.path_lengths
        return dict(nx.all_pairs_dijkstra_path_length(self.graph, weight="weight"))


EXACT_ROUTE_MAX_LANDMARKS = 15


def plan_route(graph: nx.Graph, start: str | None = None, seed: int = 0, replan: bool = False) -> LandmarkRoute:
    """Open travelling-salesman path over all landmarks on the graph's shortest-path metric.

    With ``start`` the path begins there; without, both ends are free. Up to
    EXACT_ROUTE_MAX_LANDMARKS landmarks (the paper's venues have 4 and 9) the
    path is optimal (Held-Karp dynamic programming); beyond, networkx's
    simulated annealing refined by threshold accepting (seeded) gives it.
    With ``replan`` the route's ``next_after`` plans the rest again from each
    landmark found (see :class:`LandmarkRoute`).
    """
    nodes = list(graph.nodes)
    if start is not None and start not in graph:
        raise VenueMapError(f"route start {start!r} is not a landmark id of the graph")
    if not nx.is_connected(graph):
        raise VenueMapError("the topological graph is not connected; build it with build_topological_graph")
    spl = dict(nx.all_pairs_dijkstra_path_length(graph, weight="weight"))
    dist = np.array([[spl[a][b] for b in nodes] for a in nodes], dtype=float)
    s = nodes.index(start) if start is not None else None
    order = _open_path(dist, s, seed)
    path = tuple(nodes[i] for i in order)
    length = float(sum(dist[a, b] for a, b in zip(order, order[1:])))
    return LandmarkRoute(graph, path, length, start, replan, seed, spl if replan else None)


def _open_path(dist: np.ndarray, start: int | None, seed: int) -> list[int]:
    """The shortest open path over all of ``dist``'s nodes (from ``start`` if given): exact up to
    EXACT_ROUTE_MAX_LANDMARKS nodes, annealed beyond."""
    if len(dist) <= EXACT_ROUTE_MAX_LANDMARKS:
        return _held_karp_open_path(dist, start)
    return _annealed_open_path(dist, start, seed)


def _held_karp_open_path(dist: np.ndarray, start: int | None) -> list[int]:
    """Shortest Hamiltonian path (exact), vectorised over all subsets of one size at a time."""
    n = len(dist)
    if n == 1:
        return [0]
    full = (1 << n) - 1
    cost = np.full((1 << n, n), np.inf)
    for s in [start] if start is not None else range(n):
        cost[1 << s, s] = 0.0
    bits = np.array([1 << k for k in range(n)])
    popcount = np.array([bin(m).count("1") for m in range(1 << n)])
    for size in range(1, n):
        masks = np.nonzero(popcount == size)[0]
        # best cost of extending each subset (ending anywhere in it) by city k
        ext = (cost[masks][:, :, None] + dist[None, :, :]).min(axis=1)  # (masks, k)
        free = (masks[:, None] & bits[None, :]) == 0
        m_idx, k_idx = np.nonzero(free)
        np.minimum.at(cost, (masks[m_idx] | bits[k_idx], k_idx), ext[m_idx, k_idx])
    end = int(np.argmin(cost[full]))
    path, mask = [end], full
    while mask != bits[end]:  # walk back: the predecessor that attains the optimum
        prev_mask = mask ^ bits[end]
        prev = int(np.argmin(cost[prev_mask] + dist[:, end]))
        path.append(prev)
        mask, end = prev_mask, prev
    return path[::-1]


def _annealed_open_path(dist: np.ndarray, start: int | None, seed: int) -> list[int]:
    """networkx simulated annealing + threshold accepting on the open path made a cycle.

    A dummy node is 0 away from ``start`` (or from every node) and a large
    constant away from the others, so the best cycle through it leaves from
    ``start``; removing the dummy gives the open path.
    """
    n = len(dist)
    dummy = -1
    complete = nx.Graph()
    for i in range(n):
        for j in range(i + 1, n):
            complete.add_edge(i, j, weight=float(dist[i, j]))
    big = 10.0 * (float(dist.sum()) + 1.0)
    for i in range(n):
        complete.add_edge(dummy, i, weight=0.0 if start in (None, i) else big)
    approx = nx.approximation
    cycle = approx.simulated_annealing_tsp(complete, "greedy", weight="weight", source=dummy, seed=seed, move="1-0")
    cycle = approx.threshold_accepting_tsp(complete, cycle, weight="weight", source=dummy, seed=seed, move="1-1")
    path = cycle[1:-1]
    if start is not None and path[0] != start:
        path.reverse()
    return path
