"""Floor plans of simulated malls: walkable space, shops with shopfronts, pillars.

Three sources, one :class:`FloorPlan`:

- an OpenStreetMap indoor level: corridors/areas, plus the gaps between rooms
  (open-air malls tag no corridor), are walkable; named shop rooms are shops;
- anchors: shop positions (e.g. the paper's venue maps scaled to metres, or a
  seeded random sample) joined by corridors along their minimum spanning tree
  plus short loop edges, with atria at junctions;
- the seeded procedural generator, which samples anchors and names.

A shop's front is the straight stretch of its outline on the walkable space
that the most floor looks at; its signs go there, facing the walkable side.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import networkx as nx
import numpy as np
import shapely
from scipy.spatial import Delaunay
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import linemerge

from sigframe.errors import InputError
from sigframe.venue.osm import IndoorLevel

log = logging.getLogger(__name__)

MIN_FRONT_M = 1.5  # a shop needs this much frontage to carry a sign
READ_DEPTH_M = 4.0  # the floor in front of a sign that reads it: 0.25-0.6 m letters read from 3-8 m
COLLINEAR_TOL_M = 0.1  # outline nodes closer than this to a straight line do not break a front


@dataclass(frozen=True)
class ShopSpec:
    id: str
    name: str
    polygon: Polygon
    front: LineString  # on the boundary of the walkable space
    inward: tuple[float, float]  # unit normal of the front, pointing into the walkable space


@dataclass(frozen=True)
class FloorPlan:
    """Walkable space (one connected polygon, holes = pillars/voids) and the shops on it."""

    name: str
    walkable: Polygon
    shops: tuple[ShopSpec, ...]
    attribution: str | None = None
    skipped: tuple[str, ...] = field(default=(), compare=False)  # shops left out, with reasons

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        return self.walkable.bounds

    def wall_segments(self, simplify_m: float = 0.05) -> list[tuple[tuple[float, float], tuple[float, float]]]:
        """Every edge of the walkable outline (exterior and holes): where walls stand."""
        poly = self.walkable.simplify(simplify_m, preserve_topology=True)
        segs = []
        for ring in [poly.exterior, *poly.interiors]:
            pts = list(ring.coords)
            for a, b in zip(pts, pts[1:]):
                if math.dist(a, b) > 1e-3:
                    segs.append((tuple(a), tuple(b)))
        return segs


def _largest(geom) -> Polygon:
    polys = [g for g in getattr(geom, "geoms", [geom]) if isinstance(g, Polygon) and not g.is_empty]
    if not polys:
        return Polygon()
    return max(polys, key=lambda p: p.area)


def _front_of(
    shop: Polygon, walkable: Polygon, prefer: np.ndarray | None = None, tol: float = 0.35
) -> LineString | None:
    """The straight stretch of the shop's outline on the walkable space that most floor looks at.

    A stretch scores its length times the share of the floor in front of it,
    out to ``READ_DEPTH_M``, that is walkable: a front on a narrow gap (an
    OSM room's back against the closed gap of an open-air mall) cannot be read
    from anywhere, so a shorter front on a concourse wins over it, as a real
    shop's entrance would. Near-collinear pieces of an outline (OSM ways with
    extra nodes) count as one stretch. With ``prefer`` (a direction), stretches
    whose outward normal points that way win: a free-standing shop fronts its
    corridor, not its back alley.
    """
    shared = shop.exterior.intersection(walkable.buffer(tol))
    lines = [g for g in getattr(shared, "geoms", [shared]) if isinstance(g, LineString) and g.length > 0]
    if not lines:
        return None
    merged = linemerge(lines) if len(lines) > 1 else lines[0]
    parts = [p.simplify(COLLINEAR_TOL_M) for p in getattr(merged, "geoms", [merged])]
    best: LineString | None = None
    best_score = -math.inf
    centre = np.array(shop.centroid.coords[0])
    for part in parts:
        coords = list(part.coords)
        for a, b in zip(coords, coords[1:]):  # straight pieces: signs hang on flat fronts
            seg = LineString([a, b])
            score = seg.length * _open_share(seg, shop, walkable)
            if prefer is not None:
                outward = np.array(seg.interpolate(0.5, normalized=True).coords[0]) - centre
                cos = float(outward @ prefer) / (np.linalg.norm(outward) or 1.0)
                score *= 0.25 + max(cos, 0.0)
            if score > best_score:
                best, best_score = seg, score
    return best


def _open_share(seg: LineString, shop: Polygon, walkable: Polygon) -> float:
    """The walkable share of the ``READ_DEPTH_M`` deep strip in front of ``seg``, on the side away from the shop."""
    share = 0.0
    for depth in (READ_DEPTH_M, -READ_DEPTH_M):  # left, then right of the segment
        strip = seg.buffer(depth, single_sided=True)
        if strip.area <= 0 or strip.intersection(shop).area > 0.5 * strip.area:
            continue  # the shop's own side
        share = max(share, strip.intersection(walkable).area / strip.area)
    return share


def _inward_normal(front: LineString, walkable: Polygon) -> tuple[float, float] | None:
    (ax, ay), (bx, by) = front.coords[0], front.coords[-1]
    dx, dy = bx - ax, by - ay
    norm = math.hypot(dx, dy)
    mid = front.interpolate(0.5, normalized=True)
    for sx, sy in ((-dy / norm, dx / norm), (dy / norm, -dx / norm)):
        probe = Point(mid.x + 0.6 * sx, mid.y + 0.6 * sy)
        if walkable.contains(probe):
            return (sx, sy)
    return None


def _attach_shops(
    name: str,
    walkable: Polygon,
    shops: Sequence[tuple[str, str, Polygon]],
    attribution: str | None,
    facing: Sequence[np.ndarray] | None = None,
) -> FloorPlan:
    specs, skipped = [], []
    for k, (sid, sname, poly) in enumerate(shops):
        if not poly.is_valid or poly.area < 2.0:
            skipped.append(f"{sname}: degenerate or under 2 m2")
            continue
        front = _front_of(poly, walkable, None if facing is None else facing[k])
        if front is None or front.length < MIN_FRONT_M:
            skipped.append(f"{sname}: no frontage of {MIN_FRONT_M} m on walkable space")
            continue
        inward = _inward_normal(front, walkable)
        if inward is None:
            skipped.append(f"{sname}: front does not face walkable space")
            continue
        specs.append(ShopSpec(sid, sname, poly, front, inward))
    for line in skipped:
        log.warning("%s: shop skipped: %s", name, line)
    if not specs:
        raise InputError(f"{name}: no shop has a front on the walkable space ({len(shops)} shops tried)")
    return FloorPlan(name, walkable, tuple(specs), attribution, tuple(skipped))


# ---------------------------------------------------------------- OSM


def floorplan_from_osm(level: IndoorLevel, gap_close_m: float = 10.0, link_width_m: float = 5.0) -> FloorPlan:
    """Walkable = corridors/areas plus the closed gaps between rooms; shops = named shop rooms."""
    name = f"{Path(level.source).stem} level {level.level:g}"
    rooms = level.rooms
    if not rooms:
        raise InputError(f"{level.source}: level {level.level:g} has no rooms to build shops from")
    everything = shapely.union_all([f.geometry for f in level.features if f.indoor in ("room", "area", "corridor")])
    # Open-air malls tag no corridor between their shops: close the gaps.
    envelope = everything.buffer(gap_close_m, join_style="mitre").buffer(-gap_close_m, join_style="mitre")
    solid = shapely.union_all([f.geometry for f in rooms])
    walk = envelope.difference(solid)
    corridors = [f.geometry for f in level.walkable]
    if corridors:
        walk = shapely.union_all([walk, *corridors]).difference(solid)
    walk = walk.buffer(-0.3).buffer(0.3)  # drop slivers a robot cannot use
    walkable = _link_parts(walk, solid, link_width_m, level.source)
    if walkable.is_empty or walkable.area < 20:
        raise InputError(f"{level.source}: level {level.level:g} has no walkable space between its rooms")
    shops = [(f.osm_id, f.name, _largest(f.geometry)) for f in level.shops()]
    if not shops:
        raise InputError(f"{level.source}: level {level.level:g} has no named shop rooms")
    return _attach_shops(name, walkable, shops, "Map data (c) OpenStreetMap contributors, ODbL")


def _link_parts(walk, solid, width: float, source: str) -> Polygon:
    """Join separate walkable parts (blocks across a street) to the largest by short links."""
    parts = sorted((p for p in getattr(walk, "geoms", [walk]) if p.area >= 30.0), key=lambda p: -p.area)
    if not parts:
        return Polygon()
    main = parts[0]
    for part in parts[1:]:
        link = shapely.shortest_line(main, part).buffer(width / 2.0)  # round caps overlap both
        around = _largest(shapely.union_all([main, part, link]).difference(solid))
        if around.area >= main.area + 0.9 * part.area:
            main = around
        else:  # the link has to pass through a room: carve a passage, as a mall's side door
            main = _largest(shapely.union_all([main, part, link]))
            log.info("%s: a walkable part of %.0f m2 was linked through a room", source, part.area)
    return main


# ---------------------------------------------------------------- anchors


def floorplan_from_anchors(
    name: str,
    names: Sequence[str],
    anchors: np.ndarray,
    corridor_width: float = 6.0,
    shop_width: float = 10.0,
    shop_depth: float = 7.0,
    loop_factor: float = 1.25,
) -> FloorPlan:
    """A mall with one shop centred on each anchor (e.g. a venue map's pins, in metres).

    Corridors follow the anchors' Euclidean minimum spanning tree plus the
    Delaunay edges no longer than ``loop_factor`` times the median tree edge,
    and run round every shop; each shop faces its nearest corridor neighbour.
    Shops shrink where anchors are close, so neighbours never overlap.
    """
    anchors = np.asarray(anchors, dtype=float)
    n = len(anchors)
    if n != len(names) or n < 1:
        raise InputError(f"{name}: need one anchor per shop name (got {n} anchors, {len(names)} names)")
    if n > 1 and np.min(_pairwise(anchors) + np.eye(n) * 1e9) < 3.0:
        raise InputError(f"{name}: two shop anchors are less than 3 m apart; spread the layout")
    corridor_graph, _ = _corridor_graph(anchors, loop_factor, lone_median=10.0)
    dists = _pairwise(anchors) + np.eye(n) * 1e9
    half = corridor_width / 2.0
    shops: list[tuple[str, str, Polygon]] = []
    facing: list[np.ndarray] = []
    for i in range(n):
        nearest = float(dists[i].min()) if n > 1 else 2 * shop_width
        room = max(nearest - corridor_width, 3.0)  # leave a corridor between neighbours
        width, depth = min(shop_width, 0.9 * room), min(shop_depth, 0.7 * room)
        direction = _corridor_direction(corridor_graph, anchors, i)
        normal = np.array([-direction[1], direction[0]])
        c = anchors[i]
        shops.append(
            (
                f"S{i:03d}",
                names[i],
                Polygon(
                    [
                        tuple(c - direction * depth / 2 - normal * width / 2),
                        tuple(c + direction * depth / 2 - normal * width / 2),
                        tuple(c + direction * depth / 2 + normal * width / 2),
                        tuple(c - direction * depth / 2 + normal * width / 2),
                    ]
                ),
            )
        )
        facing.append(direction)
    corridors = [LineString([anchors[i], anchors[j]]).buffer(half, cap_style="flat") for i, j in corridor_graph.edges]
    rings = [poly.buffer(half, join_style="mitre") for *_, poly in shops]
    solid = shapely.union_all([p for *_, p in shops])
    walkable = _largest(shapely.union_all(corridors + rings).difference(solid).buffer(-0.2).buffer(0.2))
    return _attach_shops(name, walkable, shops, None, facing)


def _corridor_graph(anchors: np.ndarray, loop_factor: float, lone_median: float) -> tuple[nx.Graph, float]:
    """Corridors between anchors: their Euclidean minimum spanning tree plus the Delaunay edges no longer than
    ``loop_factor`` times the tree's median edge; and that median (``lone_median`` for a single anchor)."""
    n = len(anchors)
    graph = _delaunay_graph(anchors)
    tree = nx.minimum_spanning_tree(graph)
    median = float(np.median([d for *_, d in tree.edges(data="weight")])) if n > 1 else lone_median
    corridors = nx.Graph(tree)
    corridors.add_nodes_from(range(n))
    for i, j, d in graph.edges(data="weight"):
        if d <= loop_factor * median:
            corridors.add_edge(i, j, weight=d)
    return corridors, median


def _pairwise(points: np.ndarray) -> np.ndarray:
    return np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)


def _delaunay_graph(anchors: np.ndarray) -> nx.Graph:
    n = len(anchors)
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    edges: set[tuple[int, int]] = set()
    if n >= 3:
        try:
            for simplex in Delaunay(anchors).simplices:
                for a, b in ((0, 1), (1, 2), (0, 2)):
                    edges.add(tuple(sorted((int(simplex[a]), int(simplex[b])))))
        except Exception:  # collinear anchors have no triangulation
            edges = set()
    if not edges:
        edges = {(i, j) for i in range(n) for j in range(i + 1, n)}
    for i, j in edges:
        graph.add_edge(i, j, weight=float(np.linalg.norm(anchors[i] - anchors[j])))
    return graph


def _corridor_direction(graph: nx.Graph, anchors: np.ndarray, i: int) -> np.ndarray:
    nbrs = list(graph.neighbors(i))
    if not nbrs:
        return np.array([1.0, 0.0])
    j = min(nbrs, key=lambda k: np.linalg.norm(anchors[k] - anchors[i]))
    d = anchors[j] - anchors[i]
    return d / (np.linalg.norm(d) or 1.0)


# ---------------------------------------------------------------- procedural


def procedural_floorplan(
    seed: int,
    n_shops: int = 16,
    grid_spacing_m: float = 26.0,
    corridor_width: float = 6.0,
    shop_width: float = 8.0,
    shop_depth: float = 7.0,
    loop_probability: float = 0.25,
    atrium_probability: float = 0.5,
    min_cells: int = 2,
    names: Sequence[str] | None = None,
) -> FloorPlan:
    """A seeded random mall: corridors on a grid (a random spanning tree plus loops),
    square atria at junctions with pillars, and shop units lining both corridor sides.
    ``n_shops`` units get names and signs (``names``, else seeded generated ones);
    the rest stay closed (blank fronts).
    A grid too small for them once overlaps are cut is grown by one cell, same seed.
    """
    if n_shops < 1:
        raise InputError(f"procedural mall needs at least 1 shop, got {n_shops}")
    if names is not None and len(names) != n_shops:
        raise InputError(f"procedural mall {seed}: {len(names)} shop names given for {n_shops} shops")
    rng = np.random.default_rng(seed)
    per_edge = 2 * max(1, int((grid_spacing_m - corridor_width) // shop_width))
    cells = min_cells
    while True:  # grow the grid until it has 1.5x the units needed
        grid = nx.grid_2d_graph(cells, cells)
        if (grid.number_of_nodes() - 1) * per_edge >= 1.5 * n_shops:
            break
        cells += 1
    for u, v in grid.edges:
        grid.edges[u, v]["weight"] = rng.random()
    corridors_graph = nx.minimum_spanning_tree(grid)
    for u, v in grid.edges:
        if not corridors_graph.has_edge(u, v) and rng.random() < loop_probability:
            corridors_graph.add_edge(u, v)
    pos = {node: np.array(node, dtype=float) * grid_spacing_m for node in grid.nodes}
    half = corridor_width / 2.0
    pieces = [LineString([pos[u], pos[v]]).buffer(half, cap_style="square") for u, v in corridors_graph.edges]
    atria = []
    for node, degree in corridors_graph.degree:
        if degree >= 3 and rng.random() < atrium_probability:
            atria.append(node)
            pieces.append(Point(pos[node]).buffer(half + 5.0, cap_style="square"))
    corridors = shapely.union_all(pieces)
    units = _line_corridors(
        corridors_graph,
        pos,
        corridors,
        half,
        shop_width,
        shop_depth,
        start_m=half + 0.5,
        per_side=lambda length: per_edge // 2,
    )
    if len(units) < n_shops:
        if cells >= 24:
            raise InputError(f"procedural mall {seed}: only {len(units)} shop units fit, {n_shops} asked")
        # overlaps at junctions and atria left too few units: the next grid size, same seed
        return procedural_floorplan(
            seed,
            n_shops,
            grid_spacing_m,
            corridor_width,
            shop_width,
            shop_depth,
            loop_probability,
            atrium_probability,
            min_cells=cells + 1,
            names=names,
        )
    from .names import shop_names

    generated = shop_names(rng, n_shops)  # drawn either way: the same seed, the same layout
    names = list(names) if names is not None else generated
    chosen = sorted(rng.choice(len(units), size=n_shops, replace=False))
    shops = [(f"S{k:03d}", names[k], units[i]) for k, i in enumerate(chosen)]
    walkable = _largest(corridors.difference(shapely.union_all(units)))
    for node in atria:  # a pillar in each atrium, off the corridor axes
        centre = pos[node] + np.array([half + 1.5, half + 1.5]) * rng.choice([-1, 1], 2)
        pillar = Point(centre).buffer(0.45, quad_segs=4)
        if walkable.contains(pillar.buffer(1.0)):
            walkable = walkable.difference(pillar)
    return _attach_shops(f"procedural-{seed}", walkable, shops, None)


# ---------------------------------------------------------------- the paper's venues as malls


def mall_from_anchors(
    name: str,
    landmark_names: Sequence[str],
    anchors: np.ndarray,
    seed: int,
    corridor_width: float = 6.0,
    unit_width: float = 6.0,
    unit_depth: float = 8.0,
    loop_factor: float = 1.25,
    wings: float = 0.6,
    min_others_per_landmark: int = 4,
    spread_tries: int = 4,
) -> FloorPlan:
    """A mall whose landmarks stand where ``anchors`` put them, among many other shops.

    Corridors join the anchors along their minimum spanning tree plus short loop
    edges (as :func:`floorplan_from_anchors`), and side wings (dead-end
    corridors, holding no landmark) branch off about ``wings`` of the anchors;
    junctions of three or more corridors open into atria. Shop units of
    ``unit_width`` m frontage line both sides of every corridor, fronts on the
    corridor edge, so a robot driving along sees their signs at grazing angles.
    Each landmark takes the free unit whose front is nearest its anchor; every
    other unit is a shop off the venue map, named from the pool
    (:func:`~.names.offmap_names`: disjoint from the landmarks, hard negatives
    included). At least ``min_others_per_landmark`` such shops per landmark: where
    the wings a seed draws leave fewer units, the layout is spread about its centre
    by 10% and drawn again, at most ``spread_tries`` times (a similarity, so the
    venue map's drawing of it is as faithful as before).
    """
    from .names import offmap_names

    anchors = np.asarray(anchors, dtype=float)
    n = len(anchors)
    if n != len(landmark_names) or n < 1:
        raise InputError(f"{name}: need one anchor per landmark (got {n} anchors, {len(landmark_names)} names)")
    centre = anchors.mean(axis=0)
    for attempt in range(spread_tries + 1):
        rng = np.random.default_rng([seed, 0x3A11])
        spread = anchors if attempt == 0 else centre + (anchors - centre) * 1.1**attempt
        corridors, median = _corridor_graph(spread, loop_factor, lone_median=30.0)
        pos = {i: spread[i] for i in range(n)}
        _add_wings(corridors, pos, rng, wings, median, corridor_width, corridor_width + unit_depth)
        layout = _shop_units(corridors, pos, spread, corridor_width, unit_width, unit_depth)
        if layout is not None and len(layout[2]) >= min_others_per_landmark * n:
            break
    else:
        units = 0 if layout is None else len(layout[3])
        raise InputError(
            f"{name}: the corridors hold {units} shop units even spread by 1.1^{spread_tries}, too few for "
            f"{n} landmarks and {min_others_per_landmark} other shops each; spread the anchors or lower "
            "min_others_per_landmark"
        )
    walk, landmark_unit, others, units = layout
    names = offmap_names(list(landmark_names), len(others), rng)
    shops = [(f"L{i:03d}", landmark_names[i], units[k]) for i, k in sorted(landmark_unit.items())]
    shops += [(f"S{j:03d}", names[j], units[k]) for j, k in enumerate(others)]
    walkable = _largest(walk.difference(shapely.union_all(units)).buffer(-0.2).buffer(0.2))
    return _attach_shops(name, walkable, shops, None)


def _shop_units(corridors: nx.Graph, pos: dict, anchors: np.ndarray, corridor_width, unit_width, unit_depth):
    """The walkable corridors and atria, and their shop units: each landmark (anchors' order) takes the free unit
    whose front is nearest its anchor, best-connected anchors first. None if some landmark gets no unit."""
    n = len(anchors)
    half = corridor_width / 2.0
    pieces = [LineString([pos[u], pos[v]]).buffer(half, cap_style="square") for u, v in corridors.edges]
    for node, degree in corridors.degree:
        if degree >= 3:  # an atrium where corridors meet
            pieces.append(Point(pos[node]).buffer(half + 4.0, cap_style="square"))
    walk = shapely.union_all(pieces)
    units = _line_corridors(corridors, pos, walk, half, unit_width, unit_depth, min_area_share=0.6)
    mids = [np.asarray(_unit_front_mid(u, walk)) for u in units]
    landmark_unit: dict[int, int] = {}
    for i in np.argsort([-len(list(corridors.neighbors(k))) for k in range(n)], kind="stable"):
        free = [k for k in range(len(units)) if k not in landmark_unit.values()]
        if not free:
            break
        landmark_unit[int(i)] = min(free, key=lambda k: float(np.linalg.norm(mids[k] - anchors[i])))
    if len(landmark_unit) < n:
        return None
    others = [k for k in range(len(units)) if k not in landmark_unit.values()]
    return walk, landmark_unit, others, units


def _add_wings(
    corridors: nx.Graph,
    pos: dict,
    rng: np.random.Generator,
    share: float,
    median: float,
    width: float,
    clearance: float,
) -> None:
    """Dead-end corridors holding no landmark: every end of the network runs on past its last anchor, and
    ``share`` of the other anchors get a side wing, each 0.6-1.0 times the median corridor long (at least 20 m),
    kept ``clearance`` m from other corridors so both can be lined with shops."""
    nodes = list(corridors.nodes)
    ends = [k for k in nodes if corridors.degree[k] == 1]
    inner = [k for k in nodes if corridors.degree[k] == 2]
    rng.shuffle(inner)
    for k in ends + inner[: int(round(share * len(inner)))]:
        used = [math.atan2(*(pos[j] - pos[k])[::-1]) for j in corridors.neighbors(k)]
        if corridors.degree[k] == 1:  # straight on, away from the one neighbour
            candidates = [used[0] + math.pi + rng.uniform(-0.3, 0.3) for _ in range(6)]
        else:
            candidates = [rng.uniform(-math.pi, math.pi) for _ in range(16)]
        for angle in candidates:
            if not all(abs((angle - u + math.pi) % (2 * math.pi) - math.pi) > math.radians(60) for u in used):
                continue
            length = rng.uniform(0.6, 1.0) * max(median, 20.0)
            step = np.array([math.cos(angle), math.sin(angle)])
            spur = LineString([pos[k] + clearance * step, pos[k] + length * step])
            edges = [LineString([pos[u], pos[v]]) for u, v in corridors.edges if k not in (u, v)]
            if edges and min(spur.distance(e) for e in edges) < clearance:
                continue  # it would run into another corridor's shops
            node = ("wing", k)
            pos[node] = pos[k] + length * step
            corridors.add_edge(k, node)
            break


def _line_corridors(
    corridors: nx.Graph,
    pos: dict,
    walk,
    half: float,
    unit_width: float,
    unit_depth: float,
    start_m: float | None = None,
    per_side=None,
    min_area_share: float = 0.0,
) -> list[Polygon]:
    """Shop units along both sides of every corridor, fronts on its edge, none overlapping the walk or another.

    Units start ``start_m`` along each corridor (default: past the crossing corridor's half width);
    ``per_side(length)`` of them per side (default: as many as fit); a unit cut by its neighbours to less
    than ``min_area_share`` of its size is left out."""
    start_m = half if start_m is None else start_m
    units: list[Polygon] = []
    taken = walk
    for u, v in corridors.edges:
        a, b = np.asarray(pos[u], float), np.asarray(pos[v], float)
        length = float(np.linalg.norm(b - a))
        direction = (b - a) / length
        normal = np.array([-direction[1], direction[0]])
        count = per_side(length) if per_side is not None else int((length - 2 * half) // unit_width)
        for side in (normal, -normal):
            for k in range(count):
                front_a = a + direction * (start_m + k * unit_width) + side * half
                front_b = front_a + direction * unit_width
                unit = Polygon(
                    [
                        tuple(front_a),
                        tuple(front_b),
                        tuple(front_b + side * unit_depth),
                        tuple(front_a + side * unit_depth),
                    ]
                )
                if unit.intersection(taken).area < 0.05 * unit.area:
                    unit = _largest(unit.difference(taken))
                    if unit.area >= min_area_share * unit_width * unit_depth:
                        units.append(unit)
                        taken = taken.union(unit)
    return units


def _unit_front_mid(unit: Polygon, walk) -> tuple[float, float]:
    front = unit.exterior.intersection(walk.buffer(0.05))
    point = front.centroid if not front.is_empty else unit.centroid
    return (point.x, point.y)
