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


def sign_viewpoints(
    instances: Iterable[TextInstance],
    confirmed: Mapping[str, SignageEntry],
    grid: OccupancyGrid,
    visited: set[int],
    min_score: float,
    confirm_score: float,
    found_nearby_m: float,
    distance_m: float,
) -> list[Viewpoint]:
    """A viewpoint for every text instance that may be a landmark not found yet.

    An instance gets one when its best recognition score is at least
    ``min_score`` (s_v of U_v), it was not visited, and it is not another view
    of a found landmark (``confirmed``: a strong match, >= ``confirm_score``, or
    a weak one within ``found_nearby_m`` of where that landmark was found).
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
        pose = place_viewpoint(inst.centroid, inst.normal, grid, distance_m)
        if pose is not None:
            out.append(Viewpoint(pose, float(score), inst.id))
    return out
