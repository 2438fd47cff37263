"""Viewpoints of sign candidates: where to stand to read a sign better (paper IV-C, exploitation)."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np

from ..mapping import FREE, OccupancyGrid
from ..signage import SignageEntry, TextInstance
from ..types import Pose2D, Viewpoint


def place_viewpoint(centroid, normal, grid: OccupancyGrid, distance: float) -> Pose2D | None:
    """A free pose ``distance`` m in front of a sign (along the side it was read from), facing it.

    Tries the distance, then 1 m closer and 1 m further; None when none is free.
    """
    if normal is None:
        return None
    n = np.asarray(normal, float) / (np.linalg.norm(normal) or 1.0)
    for d in (distance, distance - 1.0, distance + 1.0):
        xy = np.asarray(centroid[:2], float) + n * d
        if d > 0.5 and grid.state_at(xy) == FREE:
            return Pose2D(float(xy[0]), float(xy[1]), math.atan2(-n[1], -n[0]))
    return None


def facade_normal(
    grid: OccupancyGrid, centroid, view_normal, radius_m: float = 1.0, min_wall_m: float = 0.8
) -> np.ndarray | None:
    """The normal of the wall a sign hangs on, on the side it was read from; None where the map shows no
    straight wall there (too few occupied cells within ``radius_m``, or a corner).

    A sign read only from askew views has a viewing direction far from its
    facade's normal; a viewpoint along the facade normal looks at it head-on.
    """
    cells = grid.occupied_within(centroid, radius_m)
    if len(cells) * grid.resolution < min_wall_m:
        return None
    pts = grid.to_world(cells)
    pts = pts - pts.mean(axis=0)
    evals, evecs = np.linalg.eigh(pts.T @ pts / len(pts))
    if evals[0] > 0.1 * evals[1]:  # not a line of cells: a corner, a pillar, clutter
        return None
    normal = np.array([-evecs[1, 1], evecs[0, 1]])
    return normal if float(normal @ np.asarray(view_normal, float)) >= 0 else -normal


def sign_viewpoints(
    instances: Iterable[TextInstance],
    confirmed: Mapping[str, SignageEntry],
    grid: OccupancyGrid,
    visited: set[int],
    min_score: float,
    confirm_score: float,
    found_nearby_m: float,
    distance_m: float,
    facing: str = "view",
) -> list[Viewpoint]:
    """A viewpoint for every text instance that may be a landmark not found yet.

    An instance gets one when its best recognition score is at least
    ``min_score`` (s_v of U_v), it was not visited, and it is not another view
    of a found landmark (``confirmed``: a strong match, >= ``confirm_score``, or
    a weak one within ``found_nearby_m`` of where that landmark was found).
    ``facing``: ``view`` puts it along the mean direction the sign was read
    from, ``facade`` along the normal of the wall it hangs on (head-on), where
    the map shows one.
    """
    out = []
    for inst in instances:
        score = inst.best_score
        if score is None or score < min_score or inst.id in visited:
            continue
        done = confirmed.get(inst.best_name)
        if done is not None and (
            score >= confirm_score or math.dist(done.centroid[:2], inst.centroid[:2]) < found_nearby_m
        ):
            continue
        normal = inst.normal
        if facing == "facade" and normal is not None:
            wall = facade_normal(grid, inst.centroid, normal)
            normal = normal if wall is None else wall
        pose = place_viewpoint(inst.centroid, normal, grid, distance_m)
        if pose is not None:
            out.append(Viewpoint(pose, float(score), inst.id))
    return out


def predicted_place_viewpoint(
    grid: OccupancyGrid, place, radius_m: float, distance_m: float, tries: int = 8
) -> Pose2D | None:
    """A viewpoint facing the mapped wall nearest to a landmark's predicted ``place`` (a shop's place on the
    venue map, often inside its block: its sign hangs on the facade); None while no wall within ``radius_m``
    is mapped, or none of the ``tries`` nearest wall points has a free pose in front of it.

    The wall's normal points away from the place (out of the shop), or is the line fitted there
    (:func:`facade_normal`) turned to that side.
    """
    cells = grid.occupied_within(place, radius_m)
    if not len(cells):
        return None
    xy = np.asarray(place, float)[:2]
    walls = grid.to_world(cells)
    order = np.argsort(np.linalg.norm(walls - xy, axis=1))
    for k in order[:: max(1, len(order) // tries)][:tries]:
        w = walls[k]
        outward = w - xy if np.linalg.norm(w - xy) > grid.resolution else None
        normal = facade_normal(grid, w, outward) if outward is not None else None
        pose = place_viewpoint(w, normal if normal is not None else outward, grid, distance_m)
        if pose is not None:
            return pose
    return None


FACADE_ID_BASE = 1_000_000  # facade viewpoints get ids <= -FACADE_ID_BASE (text instances >= 0, places -1, -2, ...)


def facade_viewpoint_id(bin_key: tuple[int, int]) -> int:
    """A stable id for the facade viewpoint of a world-anchored wall bin (so a goal keeps its id between
    replannings and stays retired once visited)."""
    return -(FACADE_ID_BASE + ((bin_key[0] & 0x7FFF) << 16 | (bin_key[1] & 0xFFFF)))


def facade_viewpoints(
    grid: OccupancyGrid, wall_cells: np.ndarray, distance_m: float, bin_m: float = 4.0, min_wall_m: float = 1.0
) -> list[tuple[int, Pose2D]]:
    """Viewpoints head-on to stretches of wall: one per ``bin_m`` square of the world holding at least
    ``min_wall_m`` of ``wall_cells`` (e.g. the frontage the camera has not seen), ``distance_m`` in front of
    the wall cell nearest the stretch's middle, facing it; (id, pose) pairs, ids from :func:`facade_viewpoint_id`.

    The wall's normal is the line fitted there (:func:`facade_normal`), turned toward the free cells beside
    it, or that direction alone at a corner.
    """
    if not len(wall_cells):
        return []
    world = grid.to_world(wall_cells)
    keys = np.floor(world / bin_m).astype(np.int64)
    uniq, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    out = []
    for b in np.flatnonzero(counts * grid.resolution >= min_wall_m):
        pts, cells = world[inverse == b], wall_cells[inverse == b]
        j = int(np.argmin(np.linalg.norm(pts - pts.mean(axis=0), axis=1)))
        w, outward = pts[j], grid.toward_free(cells[j])
        if outward is None:
            continue
        normal = facade_normal(grid, w, outward)
        pose = place_viewpoint(w, normal if normal is not None else outward, grid, distance_m)
        if pose is not None:
            out.append((facade_viewpoint_id((int(uniq[b][0]), int(uniq[b][1]))), pose))
    return out
