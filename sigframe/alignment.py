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


def venue_to_right_handed(xy: np.ndarray, frame: str) -> np.ndarray:
    """Image maps have y down: flip it so a rotation, not a reflection, maps them to the world."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float)).copy()
    if frame == "image":
        xy[:, 1] = -xy[:, 1]
    return xy
