"""2D-to-3D text-instance fusion (paper IV-B, after OVIR-3D; Eq. 2)."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import ClassVar

import cv2
import numpy as np
from pydantic import Field
from rapidfuzz import fuzz

from sigframe import hookimpl
from sigframe.components import Fusion
from sigframe.registry import Params
from sigframe.signage import TextInstance, normalise_reading
from sigframe.types import Observation, TextRegion

CROP_MAX_SIDE = 256

log = logging.getLogger(__name__)


def region_centre_3d(
    region: TextRegion, obs: Observation, min_valid: int = 3, min_valid_share: float = 0.0
) -> np.ndarray | None:
    """r^3D: the region's centre back-projected with the median valid depth inside it (world frame).

    None where the region has fewer than ``min_valid`` finite, positive depths
    (NaN, zero or out-of-range depth, or a depth dropout), or where they are
    fewer than ``min_valid_share`` of its pixels: a sign beyond the depth
    sensor's range has no depth of its own, and the few valid depths in its box
    are of nearer things (a pillar, another sign) that would place it there.
    """
    if obs.depth is None:
        return None
    h, w = obs.depth.shape
    x0, y0, x1, y1 = region.box
    # the inner half of the box: its border often straddles the sign's edge
    cx, cy, hw, hh = (x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 4, (y1 - y0) / 4
    i0, i1 = int(np.clip(cy - hh, 0, h - 1)), int(np.clip(cy + hh, 0, h - 1)) + 1
    j0, j1 = int(np.clip(cx - hw, 0, w - 1)), int(np.clip(cx + hw, 0, w - 1)) + 1
    patch = obs.depth[i0:i1, j0:j1]
    valid = patch[np.isfinite(patch) & (patch > 0)]
    if valid.size < max(min_valid, min_valid_share * patch.size):
        return None
    z = float(np.median(valid))
    K = obs.intrinsics
    p_cam = np.array([(cx - K.cx) / K.fx * z, (cy - K.cy) / K.fy * z, z, 1.0])
    return (obs.world_T_camera @ p_cam)[:3]


def _instance(k: int, region: TextRegion, centre: np.ndarray, obs: Observation, keep_crop: bool = True) -> TextInstance:
    """A one-view instance of ``region``; ``keep_crop=False`` leaves its JPEG out (set it only if kept)."""
    cam = obs.world_T_camera[:3, 3]
    d = centre[:2] - cam[:2]
    n = -d / (np.linalg.norm(d) or 1.0)  # from the sign back towards where it was read
    return TextInstance(
        k,
        centre,
        region.feature.astype(np.float32).copy(),
        None if region.char_probs is None else region.char_probs.astype(np.float32).copy(),
        1,
        [(region.text, region.score)],
        n,
        obs.t,
        obs.t,
        region.area,
        encode_crop(region.crop) if keep_crop else None,
        seen_at={obs.t},
    )


def thumbnail(crop: np.ndarray | None, max_side: int = CROP_MAX_SIDE) -> np.ndarray | None:
    """A copy of a text crop no longer than ``max_side`` px: the bank keeps one per instance for
    image-level recognizers (CLIP takes 224 px), so its memory must not scale with sign size."""
    if crop is None or max(crop.shape[:2]) <= max_side:
        return crop
    scale = max_side / max(crop.shape[:2])
    size = (max(1, round(crop.shape[1] * scale)), max(1, round(crop.shape[0] * scale)))
    return cv2.resize(crop, size, interpolation=cv2.INTER_AREA)


def encode_crop(crop: np.ndarray | None, quality: int = 90) -> bytes | None:
    """The crop's thumbnail as JPEG (about a tenth of its pixels' bytes); None for no crop."""
    small = thumbnail(crop)
    if small is None or small.size == 0:
        return None
    ok, jpeg = cv2.imencode(".jpg", np.ascontiguousarray(small[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, quality])
    return jpeg.tobytes() if ok else None


def readings_agree(
    a: Sequence[tuple[str, float]], b: Sequence[tuple[str, float]], min_ratio: float, min_conf: float
) -> bool:
    """Whether two sets of readings (text, confidence) may be of one sign: False only when both hold a
    confident reading and no confident pair agrees ``min_ratio`` or more (rapidfuzz's partial ratio: how
    well the shorter reading appears within the longer, readings normalised). A fragment of a reading
    agrees with it (1.0) and a reading without confidence takes no part, so neither splits a sign;
    "梨满園" and "Kite Bookstorn" agree 0, unrelated Latin names about 0.3-0.5."""

    def confident(readings):
        return [t for t in (normalise_reading(t) for t, c in readings if c >= min_conf) if t]

    ta, tb = confident(a), confident(b)
    if not ta or not tb:
        return True
    cutoff = 100.0 * min_ratio
    return any(fuzz.partial_ratio(x, y, score_cutoff=cutoff) >= cutoff for x in ta for y in tb)


class Ovir3dFusion(Fusion):
    """Fuse regions into the 3D text bank: cos(e2D, e3D) > gamma_s and d < gamma_d (paper IV-B, Eq. 2).

    A new region joins the most similar instance that passes both tests
    (running mean of features, centroid averaged); otherwise it starts a new
    instance. Every ``merge_every`` frames instances are merged pairwise by the
    same tests, and instances seen once and not again for ``stale_s`` seconds
    are dropped (the bank's periodic merge and filter). With ``text_agree_min``
    set, a third test keeps neighbouring signs apart: both tests pass for two
    shops' signs side by side on one facade read from afar (beyond the paper).
    """

    name: ClassVar[str] = "ovir3d"

    class Params(Params):
        gamma_s: float = Field(0.5, ge=-1, le=1, description="Table I gamma_s: feature cosine threshold")
        gamma_d: float = Field(3.0, gt=0, le=50, description="Table I gamma_d: centroid distance threshold (m)")
        merge_every: int = Field(10, ge=1, le=10_000, description="frames between bank-wide merges")
        stale_s: float = Field(60.0, gt=0, le=86400, description="single-view instances older than this are dropped")
        min_region_px: float = Field(120.0, ge=0, le=1e6, description="regions smaller than this (px^2) are ignored")
        min_depth_share: float = Field(
            0.0,
            ge=0,
            le=1,
            description="a region is placed only where at least this share of the inner half of its box has "
            "depth: a sign beyond the sensor's range would be placed at the nearer things in front of it",
        )
        text_agree_min: float | None = Field(
            None,
            ge=0,
            le=1,
            description="a region joins an instance, and two instances merge, only if their confident readings "
            "agree this much (readings_agree: partial ratio); at the scene1 mall a confident 梨满園 read on its "
            "own sign joined the neighbouring Kite Bookstore's instance and was taken there (null: Eq. 2 alone)",
        )
        text_confident: float = Field(
            0.9, ge=0, le=1, description="readings at least this confident take part in text_agree_min's test"
        )

    def __init__(self, params=None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        self._bank: list[TextInstance] = []
        self._next_id = 0
        self._frames = 0
        self.skipped_no_depth = 0

    @property
    def instances(self) -> list[TextInstance]:
        return list(self._bank)

    def _similar(
        self, feature: np.ndarray, centre: np.ndarray, readings: Sequence[tuple[str, float]], inst: TextInstance
    ) -> float | None:
        e = inst.feature / (np.linalg.norm(inst.feature) or 1.0)
        cos = float(e @ feature)
        p = self.params
        if cos <= p.gamma_s or float(np.linalg.norm(inst.centroid - centre)) >= p.gamma_d:
            return None
        if p.text_agree_min is not None and not readings_agree(
            readings, inst.texts, p.text_agree_min, p.text_confident
        ):
            return None
        return cos

    def integrate(self, regions: Sequence[TextRegion], obs: Observation) -> list[TextInstance]:
        touched: dict[int, TextInstance] = {}
        for region in regions:
            if region.area < self.params.min_region_px:
                continue
            centre = region_centre_3d(region, obs, min_valid_share=self.params.min_depth_share)
            if centre is None:
                self.skipped_no_depth += 1
                continue
            best, best_cos = None, -2.0
            for inst in self._bank:
                cos = self._similar(region.feature, centre, [(region.text, region.score)], inst)
                if cos is not None and cos > best_cos:
                    best, best_cos = inst, cos
            # encode the crop only when the bank keeps it: as a new instance, or a larger view of one
            new = _instance(
                self._next_id, region, centre, obs, keep_crop=best is None or region.area > best.best_region_px
            )
            if best is None:
                self._bank.append(new)
                self._next_id += 1
                touched[new.id] = new
            else:
                best.absorb(new)
                touched[best.id] = best
        self._frames += 1
        if self._frames % self.params.merge_every == 0:
            self._merge_and_filter(obs.t)
        alive = {i.id for i in self._bank}
        return [i for i in touched.values() if i.id in alive]

    def _merge_and_filter(self, t: float) -> None:
        merged = True
        while merged:
            merged = False
            for a in range(len(self._bank)):
                for b in range(a + 1, len(self._bank)):
                    ia, ib = self._bank[a], self._bank[b]
                    e = ib.feature / (np.linalg.norm(ib.feature) or 1.0)
                    if self._similar(e, ib.centroid, ib.texts, ia) is not None:
                        ia.absorb(ib)
                        del self._bank[b]
                        merged = True
                        break
                if merged:
                    break
        self._bank = [i for i in self._bank if i.n > 1 or t - i.last_seen <= self.params.stale_s]


class SingleViewFusion(Fusion):
    """Ablation of 2D-to-3D fusion: every region is its own instance, recognised from one view.

    Regions are still placed in 3D (for the signage map), but nothing is merged
    or remembered across frames.
    """

    name: ClassVar[str] = "single-view"

    class Params(Params):
        min_region_px: float = Field(120.0, ge=0, le=1e6)

    def __init__(self, params=None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        self._last: list[TextInstance] = []
        self._next_id = 0

    @property
    def instances(self) -> list[TextInstance]:
        return list(self._last)

    def integrate(self, regions: Sequence[TextRegion], obs: Observation) -> list[TextInstance]:
        out = []
        for region in regions:
            if region.area < self.params.min_region_px:
                continue
            centre = region_centre_3d(region, obs)
            if centre is None:
                continue
            out.append(_instance(self._next_id, region, centre, obs))
            self._next_id += 1
        self._last = out
        return out


@hookimpl
def sigframe_register_components(registry) -> None:
    for cls in (Ovir3dFusion, SingleViewFusion):
        registry.add(cls)
