"""Venue-map-to-world alignment (paper IV-C): similarity with scale from >= 2 landmarks, then ICP."""

from __future__ import annotations

import itertools
import logging
import math
from typing import ClassVar

import numpy as np
from pydantic import Field
from scipy.optimize import least_squares

from sigframe import hookimpl
from sigframe.alignment import Similarity2D
from sigframe.components import Aligner
from sigframe.registry import Params

log = logging.getLogger(__name__)


def _refused(map_xy: np.ndarray, world_xy: np.ndarray, min_spread: float) -> bool:
    """True (and logged) for fewer than 2 landmarks or coincident ones: no similarity is defined."""
    why = None
    if len(map_xy) < 2:
        why = "fewer than 2 landmarks"
    elif (
        np.linalg.norm(map_xy - map_xy.mean(0), axis=1).max() < 1e-6
        or np.linalg.norm(world_xy - world_xy.mean(0), axis=1).max() < min_spread
    ):
        why = "landmarks coincide (duplicate positions)"
    if why:
        log.info("alignment refused: %s", why)
    return why is not None


def _refine(T: Similarity2D, map_xy, world_xy, weights, loss: str = "soft_l1", f_scale: float = 2.0) -> Similarity2D:
    """Levenberg-Marquardt (scipy, robust loss) on weighted residuals world - s R map - t."""

    def residual(x):
        s, th, tx, ty = x
        c, sn = math.cos(th), math.sin(th)
        pred = s * map_xy @ np.array([[c, -sn], [sn, c]]).T + (tx, ty)
        return ((pred - world_xy) * np.sqrt(weights)[:, None]).ravel()

    x0 = [T.scale, T.theta, *T.t]
    method = "lm" if loss == "linear" and len(map_xy) * 2 >= 4 else "trf"
    sol = least_squares(residual, x0, method=method, loss=loss if method == "trf" else "linear", f_scale=f_scale)
    s, th, tx, ty = sol.x
    return Similarity2D(float(s), float(th), (float(tx), float(ty)))


def icp_refine(
    T: Similarity2D, map_xy, world_xy, all_map_xy, observed_xy, max_pair_m: float = 6.0, iterations: int = 10
) -> Similarity2D:
    """ICP between every venue landmark (mapped by T) and every observed text instance (paper IV-C).

    Nearest-neighbour pairs closer than ``max_pair_m`` join the recognised
    correspondences in a robust least-squares refit, repeated until it settles.
    The result is kept only if it lowers the mean of the recognised residuals
    and the capped pair distances together: unrecognised signs pull the map
    into place, but cannot drag it away from what was recognised.
    """
    from scipy.spatial import cKDTree

    if all_map_xy is None or observed_xy is None or len(observed_xy) == 0:
        return T
    all_map_xy, observed_xy = np.asarray(all_map_xy, float), np.asarray(observed_xy, float)
    tree = cKDTree(observed_xy)

    def cost(S):
        d, _ = tree.query(S.apply(all_map_xy))
        pairs = np.minimum(d, max_pair_m)
        recognised = np.linalg.norm(S.apply(map_xy) - world_xy, axis=1)
        return float(np.concatenate([recognised, pairs]).mean())

    best = T
    for _ in range(iterations):
        d, idx = tree.query(best.apply(all_map_xy), distance_upper_bound=max_pair_m)
        ok = np.isfinite(d)
        if ok.sum() < 2:
            break
        src = np.vstack([map_xy, all_map_xy[ok]])
        dst = np.vstack([world_xy, observed_xy[idx[ok]]])
        nxt = _refine(best, src, dst, np.ones(len(src)), loss="soft_l1", f_scale=1.0)
        settled = abs(nxt.scale - best.scale) < 1e-6 * best.scale and abs(nxt.theta - best.theta) < 1e-6
        best = nxt
        if settled:
            break
    return best if cost(best) < cost(T) else T


def _finish(T: Similarity2D, map_xy, world_xy, threshold: float) -> Similarity2D:
    err = np.linalg.norm(T.apply(map_xy) - world_xy, axis=1)
    inl = err < threshold
    rms = float(np.sqrt(np.mean(err[inl] ** 2))) if inl.any() else float("inf")
    log.info(
        "alignment: scale %.4f, theta %.1f deg, %d/%d inliers, rms %.2f m",
        T.scale,
        math.degrees(T.theta),
        int(inl.sum()),
        len(err),
        rms,
    )
    return Similarity2D(T.scale, T.theta, T.t, int(inl.sum()), rms)


class MagsacAligner(Aligner):
    """Similarity with scale by MAGSAC++-style scoring and Levenberg-Marquardt refinement (paper IV-C).

    Every 2-landmark minimal sample gives a hypothesis (all pairs up to
    ``max_hypotheses``, else random ones); each is scored by the MAGSAC++
    quality, residuals marginalised over noise scales up to ``sigma_max``
    instead of one inlier threshold; the best is refined by iteratively
    reweighted least squares with the MAGSAC++ weights, then by
    Levenberg-Marquardt (scipy). Collinear sets are fine for a similarity;
    coincident ones are refused. OpenCV's estimateAffinePartial2D has no MAGSAC.
    """

    name: ClassVar[str] = "magsac"

    class Params(Params):
        sigma_max_m: float = Field(6.0, gt=0, le=100, description="largest noise scale marginalised over (m)")
        inlier_m: float = Field(6.0, gt=0, le=100, description="residual threshold reported as inliers (m)")
        max_hypotheses: int = Field(2000, ge=1, le=1_000_000)
        min_spread_m: float = Field(1.0, gt=0, le=1000, description="world landmarks closer than this are degenerate")
        icp: bool = Field(
            False, description="refine with ICP against every observed text instance (not yet evaluated in episodes)"
        )
        seed: int = Field(0, ge=0, le=2**32 - 1)

    def _weights(self, r: np.ndarray) -> np.ndarray:
        # marginalise a Gaussian inlier model over sigma in (0, sigma_max]: w(r) = mean_k exp(-r^2 / 2 s_k^2)
        sig = np.linspace(self.params.sigma_max_m / 10, self.params.sigma_max_m, 10)
        w = np.exp(-(r[:, None] ** 2) / (2 * sig[None] ** 2)).mean(axis=1)
        w[r > 3 * self.params.sigma_max_m] = 0.0
        return w

    def fit(self, map_xy: np.ndarray, world_xy: np.ndarray, all_map_xy=None, observed_xy=None) -> Similarity2D | None:
        map_xy, world_xy = np.asarray(map_xy, float), np.asarray(world_xy, float)
        if _refused(map_xy, world_xy, self.params.min_spread_m):
            return None
        n = len(map_xy)
        pairs = list(itertools.combinations(range(n), 2))
        if len(pairs) > self.params.max_hypotheses:
            rng = np.random.default_rng(self.params.seed)
            pairs = [pairs[i] for i in rng.choice(len(pairs), self.params.max_hypotheses, replace=False)]
        best, best_q = None, -1.0
        for i, j in pairs:
            T = Similarity2D.from_two(map_xy[[i, j]], world_xy[[i, j]])
            if T is None or T.scale <= 0:
                continue
            q = float(self._weights(np.linalg.norm(T.apply(map_xy) - world_xy, axis=1)).sum())
            if q > best_q:
                best, best_q = T, q
        if best is None:
            return None
        T = best
        for _ in range(5):  # IRLS with MAGSAC++ weights
            w = self._weights(np.linalg.norm(T.apply(map_xy) - world_xy, axis=1))
            if w.sum() < 1e-9:
                break
            T = _refine(T, map_xy, world_xy, w + 1e-9, loss="linear")
        if self.params.icp:
            T = icp_refine(T, map_xy, world_xy, all_map_xy, observed_xy)
        return _finish(T, map_xy, world_xy, self.params.inlier_m)


class RansacAligner(Aligner):
    """Similarity with scale by OpenCV RANSAC (cv2.estimateAffinePartial2D), then LM refinement."""

    name: ClassVar[str] = "ransac"

    class Params(Params):
        threshold_m: float = Field(6.0, gt=0, le=100, description="RANSAC reprojection threshold (m)")
        min_spread_m: float = Field(1.0, gt=0, le=1000)
        icp: bool = Field(
            False, description="refine with ICP against every observed text instance (not yet evaluated in episodes)"
        )

    def fit(self, map_xy: np.ndarray, world_xy: np.ndarray, all_map_xy=None, observed_xy=None) -> Similarity2D | None:
        import cv2

        map_xy, world_xy = np.asarray(map_xy, float), np.asarray(world_xy, float)
        if _refused(map_xy, world_xy, self.params.min_spread_m):
            return None
        if len(map_xy) == 2:
            T = Similarity2D.from_two(map_xy, world_xy)
        else:
            M, inl = cv2.estimateAffinePartial2D(
                map_xy.astype(np.float32),
                world_xy.astype(np.float32),
                method=cv2.RANSAC,
                ransacReprojThreshold=self.params.threshold_m,
            )
            if M is None:
                return None
            scale = float(math.hypot(M[0, 0], M[1, 0]))
            T = Similarity2D(scale, float(math.atan2(M[1, 0], M[0, 0])), (float(M[0, 2]), float(M[1, 2])))
            mask = inl.ravel().astype(bool)
            if mask.sum() >= 2:
                T = _refine(T, map_xy[mask], world_xy[mask], np.ones(int(mask.sum())), loss="linear")
        if T is not None and self.params.icp:
            T = icp_refine(T, map_xy, world_xy, all_map_xy, observed_xy)
        return _finish(T, map_xy, world_xy, self.params.threshold_m) if T else None


@hookimpl
def sigframe_register_components(registry) -> None:
    from .kalman import KalmanAligner

    for cls in (MagsacAligner, RansacAligner, KalmanAligner):
        registry.add(cls)
