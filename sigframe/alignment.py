"""2D similarity transforms between the venue map and the world (paper IV-C)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Similarity2D:
    """world = scale * R(theta) @ map + t, with the residuals of the fit.

    ``covariance``: of (a, b, tx, ty) = (scale cos theta, scale sin theta, t), where the aligner knows it;
    ``outliers``: indices of the correspondences the aligner judged false and left out; ``anchors``: world
    (x, y) of the landmarks fitted, and ``distortion``: metres of error per metre from the nearest of them
    that the venue map's smooth distortion adds to a place (see :meth:`position_std`); ``bend``: that
    distortion modelled where the landmarks show it (:class:`ResidualBend`), used by :meth:`place`."""

    scale: float
    theta: float
    t: tuple[float, float]
    inliers: int = 0
    rms: float = 0.0
    covariance: np.ndarray | None = field(default=None, compare=False, repr=False)
    outliers: tuple[int, ...] = ()
    anchors: np.ndarray | None = field(default=None, compare=False, repr=False)
    distortion: float = 0.0
    bend: ResidualBend | None = field(default=None, compare=False, repr=False)

    def place(self, map_xy: np.ndarray) -> np.ndarray:
        """Where a venue point is in the world: :meth:`apply`, bent as the fitted landmarks say (``bend``)."""
        w = self.apply(map_xy)
        return w if self.bend is None else w + self.bend.mean(w)

    def position_std(self, map_xy: np.ndarray) -> np.ndarray:
        """Standard deviation (m, per axis) of where this similarity puts each venue point; inf without a
        covariance. With ``bend``, its posterior variance there is added; else, with ``distortion`` and
        ``anchors``, ``distortion`` times the place's distance to the nearest anchor is added in quadrature:
        a venue map is a drawing distorted smoothly, so the fitted landmarks' residuals say little about a
        place far from all of them."""
        q = np.atleast_2d(np.asarray(map_xy, float))
        if self.covariance is None:
            return np.full(len(q), np.inf)
        std = propagate_std(self.covariance, q)
        if self.bend is not None:
            return np.sqrt(std**2 + self.bend.variance(self.apply(q)))
        if self.distortion > 0 and self.anchors is not None and len(self.anchors):
            far = np.min(np.linalg.norm(self.apply(q)[:, None, :] - self.anchors[None, :, :], axis=2), axis=1)
            std = np.sqrt(std**2 + (self.distortion * far) ** 2)
        return std

    def apply(self, xy: np.ndarray) -> np.ndarray:
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        c, s = math.cos(self.theta), math.sin(self.theta)
        R = np.array([[c, -s], [s, c]])
        return self.scale * xy @ R.T + np.asarray(self.t)

    @classmethod
    def from_linear(cls, x, **fit) -> Similarity2D:
        """The similarity of (a, b, tx, ty) = (scale cos theta, scale sin theta, t); ``fit``: inliers, rms, ..."""
        a, b, tx, ty = (float(v) for v in x)
        return cls(math.hypot(a, b), math.atan2(b, a), (tx, ty), **fit)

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


@dataclass(frozen=True)
class ResidualBend:
    """What a similarity leaves of a venue map's smooth distortion: a Gaussian process over the fitted
    landmarks' residuals (world metres; squared-exponential kernel of prior std ``std_m`` and correlation
    length ``length_m``, the two axes independent), conditioned on them with ``noise_m`` per axis (a sign's
    offset from where its shop is drawn). Near the landmarks found it says how the map is bent there, and is
    sure of it; far from them it falls back to the prior (a mean of 0, std ``std_m``). Inputs are world
    points, as the similarity puts venue points."""

    inputs: np.ndarray
    alpha: np.ndarray
    gram_inv: np.ndarray
    std_m: float
    length_m: float

    @classmethod
    def fit(cls, world_xy, residuals, std_m: float, length_m: float, noise_m: float) -> ResidualBend:
        x = np.atleast_2d(np.asarray(world_xy, float))
        gram = _squared_exponential(x, x, std_m, length_m) + noise_m**2 * np.eye(len(x))
        gram_inv = np.linalg.inv(gram)
        return cls(x, gram_inv @ np.atleast_2d(np.asarray(residuals, float)), gram_inv, std_m, length_m)

    def mean(self, world_xy) -> np.ndarray:
        """(m, 2) the bend expected at each world point (m)."""
        return _squared_exponential(np.atleast_2d(world_xy), self.inputs, self.std_m, self.length_m) @ self.alpha

    def variance(self, world_xy) -> np.ndarray:
        """(m,) the bend's posterior variance per axis at each world point (m^2)."""
        k = _squared_exponential(np.atleast_2d(world_xy), self.inputs, self.std_m, self.length_m)
        return np.maximum(0.0, self.std_m**2 - np.einsum("ij,jk,ik->i", k, self.gram_inv, k))


def _squared_exponential(a: np.ndarray, b: np.ndarray, std_m: float, length_m: float) -> np.ndarray:
    d2 = np.sum((a[:, None, :] - b[None, :, :]) ** 2, axis=2)
    return std_m**2 * np.exp(-0.5 * d2 / length_m**2)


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
    A = np.vstack([similarity_jacobian(xy) for xy in m])
    normal = A.T @ A
    if len(m) < 2 or np.linalg.matrix_rank(normal) < 4:
        return np.full(len(q), np.inf)
    return propagate_std(sigma_m**2 * np.linalg.inv(normal), q)


def similarity_jacobian(xy) -> np.ndarray:
    """d(world)/d(a, b, tx, ty) at venue point ``xy``: world = [[a, -b], [b, a]] xy + t is linear in them."""
    x, y = float(xy[0]), float(xy[1])
    return np.array([[x, -y, 1.0, 0.0], [y, x, 0.0, 1.0]])


def propagate_std(cov: np.ndarray, query_xy: np.ndarray) -> np.ndarray:
    """Per-axis standard deviation of the world position of each venue point, given the (a, b, tx, ty)
    covariance."""
    out = np.empty(len(query_xy))
    for k, xy in enumerate(query_xy):
        J = similarity_jacobian(xy)
        out[k] = math.sqrt(max(0.0, float(np.trace(J @ cov @ J.T))) / 2.0)
    return out


def venue_to_right_handed(xy: np.ndarray, frame: str) -> np.ndarray:
    """Image maps have y down: flip it so a rotation, not a reflection, maps them to the world."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float)).copy()
    if frame == "image":
        xy[:, 1] = -xy[:, 1]
    return xy
