"""Topological graph, h-hop neighbours and the TSP landmark route (paper IV-A)."""

from __future__ import annotations

import itertools
import math

import networkx as nx
import numpy as np
import pytest

from sigframe.errors import VenueMapError
from sigframe.venue.model import Landmark, VenueMap
from sigframe.venue.topology import build_topological_graph, hop_neighbours, plan_route


def venue_of(points, names=None):
    names = names or [f"S{i}" for i in range(len(points))]
    return VenueMap(
        landmarks=tuple(Landmark(f"L{i}", n, tuple(map(float, p))) for i, (p, n) in enumerate(zip(points, names))),
        frame="image",
        source="test",
    )


def test_edges_below_gamma_map_and_isolated_groups_joined_by_nearest_nodes():
    # two clusters 100 px apart internally, 500 px between them
    pts = [(0, 0), (100, 0), (200, 0), (700, 0), (800, 0)]
    g = build_topological_graph(venue_of(pts), gamma_map=150)
    threshold = {tuple(sorted(e)) for e, j in nx.get_edge_attributes(g, "joined").items() if not j}
    joined = {tuple(sorted(e)) for e, j in nx.get_edge_attributes(g, "joined").items() if j}
    assert threshold == {("L0", "L1"), ("L1", "L2"), ("L3", "L4")}
    assert joined == {("L2", "L3")}  # the nearest pair of the two subgraphs
    assert g.edges["L2", "L3"]["weight"] == pytest.approx(500)
    assert nx.is_connected(g)


def test_three_components_are_merged_with_shortest_links():
    pts = [(0, 0), (1000, 0), (1000, 300), (0, 1500)]
    g = build_topological_graph(venue_of(pts), gamma_map=10)
    assert nx.is_connected(g) and g.number_of_edges() == 3
    assert set(map(frozenset, g.edges)) == {frozenset(e) for e in [("L1", "L2"), ("L0", "L1"), ("L0", "L3")]}


def test_hop_neighbours():
    pts = [(0, 0), (100, 0), (200, 0), (300, 0)]
    g = build_topological_graph(venue_of(pts), gamma_map=150)
    assert hop_neighbours(g, "L0", 0) == {"L0"}
    assert hop_neighbours(g, "L0", 1) == {"L0", "L1"}
    assert hop_neighbours(g, "L1", 1) == {"L0", "L1", "L2"}
    assert hop_neighbours(g, "L0", 2) == {"L0", "L1", "L2"}
    with pytest.raises(VenueMapError, match="not in the topological graph"):
        hop_neighbours(g, "nope", 1)


def brute_force_open_path(g, start=None):
    spl = dict(nx.all_pairs_dijkstra_path_length(g))
    nodes = list(g.nodes)
    best = math.inf
    for perm in itertools.permutations(nodes):
        if start is not None and perm[0] != start:
            continue
        best = min(best, sum(spl[a][b] for a, b in zip(perm, perm[1:])))
    return best


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_route_is_optimal_on_small_venues(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 1000, size=(7, 2))
    g = build_topological_graph(venue_of(pts), gamma_map=400)
    free = plan_route(g, seed=seed)
    assert sorted(free.order) == sorted(g.nodes)
    assert free.length == pytest.approx(brute_force_open_path(g), rel=1e-9)
    fixed = plan_route(g, start="L3", seed=seed)
    assert fixed.order[0] == "L3"
    assert fixed.length == pytest.approx(brute_force_open_path(g, "L3"), rel=1e-9)


def test_route_on_a_line_walks_it_in_order():
    pts = [(x, 0) for x in (0, 100, 200, 300, 400)]
    g = build_topological_graph(venue_of(pts), gamma_map=150)
    assert plan_route(g, start="L0").order == ("L0", "L1", "L2", "L3", "L4")
    assert plan_route(g, start="L4").order == ("L4", "L3", "L2", "L1", "L0")


def test_large_venue_route_starts_right_and_beats_nearest_neighbour():
    rng = np.random.default_rng(11)
    pts = rng.uniform(0, 1000, size=(40, 2))
    g = build_topological_graph(venue_of(pts), gamma_map=250)
    route = plan_route(g, start="L7", seed=0)
    assert route.order[0] == "L7" and sorted(route.order) == sorted(g.nodes)
    spl = dict(nx.all_pairs_dijkstra_path_length(g))
    tour, left = ["L7"], set(g.nodes) - {"L7"}
    while left:  # greedy nearest-neighbour path, the baseline any TSP heuristic must beat
        tour.append(min(left, key=lambda n: spl[tour[-1]][n]))
        left.remove(tour[-1])
    greedy = sum(spl[a][b] for a, b in zip(tour, tour[1:]))
    assert route.length <= greedy


def test_route_is_repeatable_for_a_seed():
    rng = np.random.default_rng(5)
    g = build_topological_graph(venue_of(rng.uniform(0, 100, size=(30, 2))), gamma_map=20)
    assert plan_route(g, seed=4).order == plan_route(g, seed=4).order


def test_next_after_skips_found_landmarks():
    pts = [(x, 0) for x in (0, 100, 200, 300)]
    route = plan_route(build_topological_graph(venue_of(pts), 150), start="L0")
    assert route.next_after("L0") == "L1"
    assert route.next_after("L0", found={"L1"}) == "L2"
    assert route.next_after("L3", found={"L0", "L1", "L2"}) is None


def test_a_replanned_route_goes_on_from_where_the_robot_entered_it_not_from_the_routes_far_end():
    pts = [(x, 0) for x in range(0, 700, 100)]  # L0 ... L6 on a line
    graph = build_topological_graph(venue_of(pts), 150)
    fixed, replanned = plan_route(graph, start="L0"), plan_route(graph, start="L0", replan=True)
    assert fixed.order == replanned.order == tuple(f"L{i}" for i in range(7))
    # the robot entered the route at L4 and has found L5 and L6 since: the fixed route wraps to L0, 600 away
    assert fixed.next_after("L6", found={"L4", "L5"}) == "L0"
    assert replanned.next_after("L6", found={"L4", "L5"}) == "L3"
    assert replanned.next_after("L3", found={"L0", "L1", "L2", "L4", "L5", "L6"}) is None


def test_a_route_from_the_robots_place_starts_at_the_near_end_of_the_landmarks_left():
    pts = [(x, 0) for x in range(0, 700, 100)]  # L0 ... L6 on a line
    route = plan_route(build_topological_graph(venue_of(pts), 150), start="L0")
    # at 510 with L2, L3 and L6 left: L6 first (110 + 300 + 100) beats L3 first (210 + 100 + 400)
    legs = {lid: math.dist((510, 0), pts[int(lid[1])]) for lid in ("L2", "L3", "L6")}
    assert route.next_from(legs) == "L6"
    # at 280, nearer L3: L2 first sweeps the line once (80 + 100 + 300) and beats the nearest, L3 (20 + 100 + 400)
    legs = {lid: math.dist((280, 0), pts[int(lid[1])]) for lid in ("L2", "L3", "L6")}
    assert route.next_from(legs) == "L2"
    assert route.next_from({}) is None
    with pytest.raises(VenueMapError, match=r"\['X'\] are not on the route"):
        route.next_from({"L2": 1.0, "X": 2.0})


def test_single_and_two_landmark_venues():
    g1 = build_topological_graph(venue_of([(0, 0)]), 150)
    assert plan_route(g1).order == ("L0",)
    g2 = build_topological_graph(venue_of([(0, 0), (50, 0)]), 150)
    assert plan_route(g2, start="L1").order == ("L1", "L0")


def test_bad_route_inputs():
    g = build_topological_graph(venue_of([(0, 0), (50, 0)]), 150)
    with pytest.raises(VenueMapError, match="route start 'X'"):
        plan_route(g, start="X")
    with pytest.raises(VenueMapError, match="gamma_map must be > 0"):
        build_topological_graph(venue_of([(0, 0)]), 0)


def test_tsp_plugin_resolves_start_by_name(venues):
    from sigframe import default_registry

    venue = venue_of([(0, 0), (100, 0), (200, 0)], names=["Alpha", "Beta", "Gamma"])
    tsp = default_registry().get("route", "tsp").cls
    route = tsp(tsp.Params(start="Gamma")).plan(venue)
    assert route.order == ("L2", "L1", "L0")
    with pytest.raises(VenueMapError, match="no landmark 'Delta'; landmarks: Alpha, Beta, Gamma"):
        tsp(tsp.Params(start="Delta")).plan(venue)
