"""2D similarity transforms between the venue map and the world (paper IV-C)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Similarity2D:
    """world = scale * R(theta) @ map + t, with the residuals of the fit."""

    scale: float
    theta: float
    t: tuple[float, float]
    inliers: int = 0
    rms: float = 0.0

    def apply(self, xy: np.ndarray) -> np.ndarray:
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        c, s = math.cos(self.theta), math.sin(self.theta)
        R = np.array([[c, -s], [s, c]])
        return self.scale * xy @ R.T + np.asarray(self.t)

    @classmethod
    def from_two(cls, a: np.ndarray, b: np.ndarray) -> Similarity2D | None:
        """Exact similarity mapping two map points a[0], a[1] onto b[0], b[1]."""
        da, db = a[1] - a[0], b[1] - b[0]
        na, nb = float(np.linalg.norm(da)), float(np.linalg.norm(db))
        if na < 1e-9 or nb < 1e-9:
            return None
        theta = math.atan2(db[1], db[0]) - math.atan2(da[1], da[0])
        scale = nb / na
        c, s = math.cos(theta), math.sin(theta)
        t = b[0] - scale * np.array([[c, -s], [s, c]]) @ a[0]
        return cls(scale, theta, (float(t[0]), float(t[1])))


def prediction_std(map_xy: np.ndarray, query_xy: np.ndarray, sigma_m: float) -> np.ndarray:
    """Standard deviation (m, per axis) of where a similarity fitted to landmarks at ``map_xy``
    puts each ``query_xy``, when each landmark's world position is off by ``sigma_m`` (isotropic).

    The similarity is linear in (a, b, tx, ty) = (s cos, s sin, t): the least-squares
    covariance sigma^2 (A^T A)^-1, propagated to the query. It grows with the query's
    distance from the landmarks over their spread: two landmarks 8 m apart put one
    40 m away to within about 7 sigma. Infinite when fewer than two distinct landmarks.
    """
    m = np.atleast_2d(np.asarray(map_xy, float))
    q = np.atleast_2d(np.asarray(query_xy, float))
    A = np.zeros((2 * len(m), 4))
    A[0::2] = np.column_stack([m[:, 0], -m[:, 1], np.ones(len(m)), np.zeros(len(m))])
    A[1::2] = np.column_stack([m[:, 1], m[:, 0], np.zeros(len(m)), np.ones(len(m))])
    normal = A.T @ A
    if len(m) < 2 or np.linalg.matrix_rank(normal) < 4:
        return np.full(len(q), np.inf)
    cov = sigma_m**2 * np.linalg.inv(normal)
    out = np.empty(len(q))
    for k, (x, y) in enumerate(q):
        J = np.array([[x, -y, 1.0, 0.0], [y, x, 0.0, 1.0]])
        out[k] = math.sqrt(max(0.0, float(np.trace(J @ cov @ J.T))) / 2.0)
    return out


def venue_to_right_handed(xy: np.ndarray, frame: str) -> np.ndarray:
    """Image maps have y down: flip it so a rotation, not a reflection, maps them to the world."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float)).copy()
    if frame == "image":
        xy[:, 1] = -xy[:, 1]
    return xy
