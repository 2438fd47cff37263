"""Venue-map alignment that knows what it does not know: a Kalman filter over the similarity (beyond the paper)."""

from __future__ import annotations

import itertools
import logging
import math
from typing import ClassVar

import numpy as np
from pydantic import Field
from scipy.stats import chi2

from sigframe.alignment import ResidualBend, Similarity2D, similarity_jacobian
from sigframe.components import Aligner
from sigframe.registry import Params

from . import _refused

log = logging.getLogger(__name__)


class KalmanAligner(Aligner):
    """The venue-map-to-world similarity tracked by a Kalman filter as landmarks arrive (paper IV-C's alignment,
    with its uncertainty; filterpy).

    world = s R(theta) map + t is linear in x = (a, b, tx, ty) = (s cos theta, s sin theta, t): a landmark is
    a 2-D measurement z = H(map) x, H = [[mx, -my, 1, 0], [my, mx, 0, 1]], with noise ``landmark_sigma_m``
    per axis (the venue map's distortion and a sign's offset from where its shop is drawn). The prior is wide
    on translation (``translation_prior_m``) and on (a, b) has standard deviation ``scale_prior_factor`` times
    a scale guess: the extent of the text instances seen so far over the venue map's extent (a weak prior
    that only matters while two landmarks are close together).

    Landmarks are fused in the order they arrive (the order of ``map_xy``); each one after the first two is
    gated by the Mahalanobis distance of its innovation (chi-square, 2 dof, ``gate_probability``): one that
    fails is judged a false recognition, left out and reported in ``outliers``, once ``min_agreeing``
    landmarks agree. A venue map is a drawing, not a survey: the noise is ``landmark_sigma_m`` or the
    robust spread (median) of all the landmarks' residuals, whichever is larger (re-estimated until it settles), so
    a map distorted by 10 m does not make its true landmarks outliers. A false landmark among the
    first two would reject the true ones after it, so the filter starts from every pair (up to
    ``max_starts``) and keeps the run that accepts most landmarks (then the lowest summed NIS). The result
    carries the posterior covariance and, as ``inliers``, how many landmarks agree (fewer than were fitted
    when too few agree to refuse any): :meth:`Similarity2D.position_std` gives how well it places any venue
    point, e.g. the next landmark g of Eq. 3. With ``bend_std_fraction`` the smooth bend the similarity
    leaves is modelled too (:class:`~sigframe.alignment.ResidualBend`, a Gaussian process over the residuals):
    places are bent as the landmarks near them are, the gate allows for the bend where the landmark is, and
    every landmark kept is judged again against the fit of all the others.
    """

    name: ClassVar[str] = "kalman"

    class Params(Params):
        landmark_sigma_m: float = Field(
            3.0, gt=0, le=100, description="per-axis noise of a landmark's world position given the venue map (m)"
        )
        gate_probability: float = Field(
            0.999, gt=0.5, lt=1, description="chi-square gate: a landmark outside it is judged a false recognition"
        )
        scale_prior_factor: float = Field(
            3.0, gt=0, le=1000, description="std of (a, b) over the scale guess (seen extent / venue extent)"
        )
        translation_prior_m: float = Field(1000.0, gt=0, le=1e6, description="std of the translation prior (m)")
        max_starts: int = Field(200, ge=1, le=100_000, description="landmark pairs the filter is started from")
        min_agreeing: int = Field(
            4, ge=3, le=1000, description="landmarks that must agree before any other is judged false"
        )
        min_spread_m: float = Field(1.0, gt=0, le=1000, description="world landmarks closer than this are degenerate")
        distortion_per_m: float = Field(
            0.0,
            ge=0,
            le=2,
            description="error a place's prediction gains per metre from the nearest fitted landmark, added to "
            "the filter's standard deviation in quadrature: the landmarks' residuals say how well the map fits "
            "where they are, not far from them (beyond the paper; 0: the filter's covariance alone, which "
            "benchmarks/alignment_calibration.py finds 2.8x too confident on the suite, 0.2 about calibrated)",
        )
        bend_std_fraction: float | None = Field(
            None,
            gt=0,
            le=1,
            description="prior std of the venue map's smooth bend that the similarity leaves, as a fraction of the "
            "venue's extent in the world (its extent on the map times the fitted scale): a Gaussian process over "
            "the landmarks' residuals (ResidualBend, beyond the paper) bends the predicted places as the "
            "landmarks near them are bent, and gates a new landmark by how bent the map may be where it is, "
            "loosely far from the landmarks found and tightly beside them; it replaces distortion_per_m "
            "(None: no bend model)",
        )
        bend_length_fraction: float = Field(
            0.25, gt=0, le=10, description="the bend's correlation length, as a fraction of the venue's world extent"
        )

    def fit(self, map_xy: np.ndarray, world_xy: np.ndarray, all_map_xy=None, observed_xy=None) -> Similarity2D | None:
        p = self.params
        map_xy, world_xy = np.asarray(map_xy, float), np.asarray(world_xy, float)
        if _refused(map_xy, world_xy, p.min_spread_m):
            return None
        s0 = self._scale_guess(map_xy, world_xy, all_map_xy, observed_xy)
        extent = _spread(all_map_xy if all_map_xy is not None else map_xy)  # venue units
        sigma = p.landmark_sigma_m
        for _ in range(4):  # the venue map's distortion, estimated from the residuals until it settles
            run = self._best_run(map_xy, world_xy, sigma, s0, extent)
            if run is None:
                return None
            # the median over every landmark: robust to a minority of false ones, not biased by the gate
            err = np.linalg.norm(Similarity2D.from_linear(run[0]).apply(map_xy) - world_xy, axis=1)
            robust = float(np.median(err)) / 1.1774 if len(err) >= 3 else 0.0  # Rayleigh median: 1.1774 sigma
            new_sigma = max(p.landmark_sigma_m, robust)
            if abs(new_sigma - sigma) < 0.05 * sigma:
                break
            sigma = new_sigma
        x, P, kept = run
        n, agreeing = len(map_xy), len(kept)
        if agreeing < min(p.min_agreeing, n):  # too few agree to judge any of them: fit them all, refuse none
            x, P, kept = self._filter(map_xy, world_xy, sigma, s0, extent, range(n), gate=np.inf)
        elif p.bend_std_fraction is not None:
            x, P, kept = self._judged_one_by_one(map_xy, world_xy, sigma, s0, extent, kept)
            agreeing = len(kept)
        err = np.linalg.norm(Similarity2D.from_linear(x).apply(map_xy[kept]) - world_xy[kept], axis=1)
        outliers = tuple(k for k in range(n) if k not in kept)
        if outliers:
            log.info("alignment: landmarks %s do not fit the others (false recognitions?)", list(outliers))
        return Similarity2D.from_linear(
            x,
            inliers=agreeing,
            rms=float(np.sqrt(np.mean(err**2))),
            covariance=P,
            outliers=outliers,
            anchors=world_xy[kept],
            distortion=p.distortion_per_m,
            bend=self._bend(x, map_xy[kept], world_xy[kept], extent),
        )

    def _best_run(self, map_xy, world_xy, sigma: float, s0: float, extent: float):
        """The filter started from each landmark pair; the run that keeps most landmarks (then lowest NIS)."""
        gate = float(chi2.ppf(self.params.gate_probability, df=2))
        n, best = len(map_xy), None
        for i, j in itertools.islice(itertools.combinations(range(n), 2), self.params.max_starts):
            order = [i, j, *(k for k in range(n) if k not in (i, j))]
            x, P, kept, nis = self._filter(map_xy, world_xy, sigma, s0, extent, order, gate, with_nis=True)
            if math.hypot(x[0], x[1]) <= 1e-9:
                continue
            if best is None or (len(kept), -nis) > best[0]:
                best = ((len(kept), -nis), (x, P, sorted(kept)))
        return None if best is None else best[1]

    def _filter(self, map_xy, world_xy, sigma, s0, extent, order, gate, with_nis=False):
        """Fuse the landmarks in ``order``; after the first two, one whose innovation fails the gate is left out."""
        from filterpy.kalman import KalmanFilter

        p = self.params
        kf = KalmanFilter(dim_x=4, dim_z=2)
        kf.x = np.zeros(4)
        kf.P = np.diag([(p.scale_prior_factor * s0) ** 2] * 2 + [p.translation_prior_m**2] * 2)
        kf.R = np.eye(2) * sigma**2
        kept, nis = [], 0.0
        for k in order:
            H = similarity_jacobian(map_xy[k])
            if len(kept) >= 2 and (with_nis or np.isfinite(gate)):
                d2 = self._distance2(kf.x, kf.P, kf.R, map_xy, world_xy, k, kept, extent)
                if d2 > gate:
                    continue
                nis += d2
            kf.update(world_xy[k], H=H)
            kept.append(k)
        out = (kf.x.copy(), kf.P.copy(), sorted(kept))
        return (*out, nis) if with_nis else out

    def _distance2(self, x, P, R, map_xy, world_xy, k, kept, extent: float) -> float:
        """Squared Mahalanobis distance of landmark k from where the fit (x, P) of the landmarks ``kept`` puts
        it; with a bend model, from the map bent as they say, as unsure as the bend is there."""
        H = similarity_jacobian(map_xy[k])
        y, S = world_xy[k] - H @ x, H @ P @ H.T + R
        bend = self._bend(x, map_xy[kept], world_xy[kept], extent)
        if bend is not None:
            w = (H @ x)[None]
            y = y - bend.mean(w)[0]
            S = H @ P @ H.T + (self.params.landmark_sigma_m**2 + bend.variance(w)[0]) * np.eye(2)
        return float(y @ np.linalg.solve(S, y))

    def _judged_one_by_one(self, map_xy, world_xy, sigma, s0, extent: float, kept: list[int]):
        """With a bend model the order of fusing matters more: a false landmark fused early bends the map to
        itself and lets its neighbours through. So each landmark kept is judged again against the fit of all
        the others, and the worst is left out while it fails the gate and ``min_agreeing`` others remain."""
        gate = float(chi2.ppf(self.params.gate_probability, df=2))
        R = np.eye(2) * sigma**2
        kept = list(kept)
        while len(kept) > self.params.min_agreeing:
            worst, k = -1.0, None
            for j in kept:
                others = [i for i in kept if i != j]
                x, P, _ = self._filter(map_xy, world_xy, sigma, s0, extent, others, gate=np.inf)
                d2 = self._distance2(x, P, R, map_xy, world_xy, j, others, extent)
                if d2 > worst:
                    worst, k = d2, j
            if worst <= gate:
                break
            kept.remove(k)
        return self._filter(map_xy, world_xy, sigma, s0, extent, kept, gate=np.inf)

    def _bend(self, x, map_xy, world_xy, extent: float) -> ResidualBend | None:
        """The bend (``bend_std_fraction``) of the similarity x's residuals at these landmarks, for a venue map
        ``extent`` units across; None when off."""
        p = self.params
        if p.bend_std_fraction is None:
            return None
        T = Similarity2D.from_linear(x)
        metres = max(T.scale * extent, 1e-6)  # the venue's extent in the world
        inputs = T.apply(map_xy)
        return ResidualBend.fit(
            inputs,
            np.asarray(world_xy, float) - inputs,
            p.bend_std_fraction * metres,
            p.bend_length_fraction * metres,
            p.landmark_sigma_m,
        )

    def _scale_guess(self, map_xy, world_xy, all_map_xy, observed_xy) -> float:
        """World metres per venue unit: the spread of what was seen over the spread of the venue map."""
        venue = _spread(all_map_xy if all_map_xy is not None else map_xy)
        seen = max(_spread(world_xy), _spread(observed_xy) if observed_xy is not None and len(observed_xy) else 0.0)
        return seen / venue if venue > 1e-9 and seen > 0 else 1.0


def _spread(xy) -> float:
    """The larger side of the bounding box of the points (0 for fewer than two)."""
    xy = np.atleast_2d(np.asarray(xy, float))
    return float(np.ptp(xy, axis=0).max()) if len(xy) > 1 else 0.0
