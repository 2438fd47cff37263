"""Venue-map alignment that knows what it does not know: a Kalman filter over the similarity (beyond the paper)."""

from __future__ import annotations

import itertools
import logging
import math
from typing import ClassVar

import numpy as np
from pydantic import Field
from scipy.stats import chi2

from sigframe.alignment import Similarity2D, similarity_jacobian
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
    point, e.g. the next landmark g of Eq. 3.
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

    def fit(self, map_xy: np.ndarray, world_xy: np.ndarray, all_map_xy=None, observed_xy=None) -> Similarity2D | None:
        p = self.params
        map_xy, world_xy = np.asarray(map_xy, float), np.asarray(world_xy, float)
        if _refused(map_xy, world_xy, p.min_spread_m):
            return None
        s0 = self._scale_guess(map_xy, world_xy, all_map_xy, observed_xy)
        sigma = p.landmark_sigma_m
        for _ in range(4):  # the venue map's distortion, estimated from the residuals until it settles
            run = self._best_run(map_xy, world_xy, sigma, s0)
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
            x, P, kept = self._filter(map_xy, world_xy, sigma, s0, range(n), gate=np.inf)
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
        )

    def _best_run(self, map_xy, world_xy, sigma: float, s0: float):
        """The filter started from each landmark pair; the run that keeps most landmarks (then lowest NIS)."""
        gate = float(chi2.ppf(self.params.gate_probability, df=2))
        n, best = len(map_xy), None
        for i, j in itertools.islice(itertools.combinations(range(n), 2), self.params.max_starts):
            order = [i, j, *(k for k in range(n) if k not in (i, j))]
            x, P, kept, nis = self._filter(map_xy, world_xy, sigma, s0, order, gate, with_nis=True)
            if math.hypot(x[0], x[1]) <= 1e-9:
                continue
            if best is None or (len(kept), -nis) > best[0]:
                best = ((len(kept), -nis), (x, P, sorted(kept)))
        return None if best is None else best[1]

    def _filter(self, map_xy, world_xy, sigma, s0, order, gate, with_nis=False):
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
            if len(kept) >= 2:
                y = world_xy[k] - H @ kf.x
                d2 = float(y @ np.linalg.solve(H @ kf.P @ H.T + kf.R, y))
                if d2 > gate:
                    continue
                nis += d2
            kf.update(world_xy[k], H=H)
            kept.append(k)
        out = (kf.x.copy(), kf.P.copy(), sorted(kept))
        return (*out, nis) if with_nis else out

    def _scale_guess(self, map_xy, world_xy, all_map_xy, observed_xy) -> float:
        """World metres per venue unit: the spread of what was seen over the spread of the venue map."""

        def spread(xy):
            xy = np.atleast_2d(np.asarray(xy, float))
            return float(np.ptp(xy, axis=0).max()) if len(xy) > 1 else 0.0

        venue = spread(all_map_xy if all_map_xy is not None else map_xy)
        seen = max(spread(world_xy), spread(observed_xy) if observed_xy is not None and len(observed_xy) else 0.0)
        return seen / venue if venue > 1e-9 and seen > 0 else 1.0
