"""The venue map a user would have: a distorted, non-metric drawing of the mall.

From the true shop positions: a global similarity transform (rotation, scale to
pixels, translation), a smooth non-linear warp (a sum of Gaussian bumps),
per-label jitter, optionally dropped or extra labels; drawn in the style of the
paper's Google-My-Maps maps (blue pins, names beside them) so that the core's
image parser reads it back.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from sigframe.fonts import cjk_font_path
from sigframe.truth import WorldTruth
from sigframe.venue.model import Landmark, VenueMap


@dataclass(frozen=True)
class MapDistortion:
    rotation_deg: float = 20.0  # largest |rotation| of the drawing against the world
    width_px: int = 1600
    warp: float = 0.06  # warp amplitude, as a fraction of the venue's extent
    jitter_px: float = 4.0
    drop_rate: float = 0.0
    extra_labels: int = 0


class MapWarp:
    """world (m) -> map (px): similarity, then a smooth warp, in one callable."""

    def __init__(self, bounds, rng: np.random.Generator, d: MapDistortion) -> None:
        x0, y0, x1, y1 = bounds
        self.centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        extent = max(x1 - x0, y1 - y0, 1.0)
        self.theta = math.radians(rng.uniform(-d.rotation_deg, d.rotation_deg))
        margin = 0.12
        self.scale = d.width_px * (1 - 2 * margin) / extent  # px per metre
        self.size = (d.width_px, int(d.width_px * max(0.45, (y1 - y0 + 0.3 * extent) / (extent * 1.1))))
        self.bumps_c = self.centre + rng.uniform(-0.5, 0.5, (4, 2)) * extent
        self.bumps_a = rng.normal(0, d.warp * extent, (4, 2))
        self.sigma = 0.35 * extent

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        diff = pts[:, None, :] - self.bumps_c[None]
        weight = np.exp(-np.sum(diff**2, axis=2) / (2 * self.sigma**2))
        warped = pts + weight @ self.bumps_a
        c, s = math.cos(self.theta), math.sin(self.theta)
        rel = (warped - self.centre) @ np.array([[c, s], [-s, c]])
        # image frame: x right, y down
        return np.stack([self.size[0] / 2 + rel[:, 0] * self.scale, self.size[1] / 2 - rel[:, 1] * self.scale], axis=1)


def _pin(draw: ImageDraw.ImageDraw, tip: tuple[float, float], r: float) -> tuple[float, float]:
    x, y = tip
    head = (x, y - 2.1 * r)
    draw.ellipse((head[0] - r - 2, head[1] - r - 2, head[0] + r + 2, head[1] + r + 2), fill=(255, 255, 255))
    draw.polygon([(x, y), (head[0] - 0.86 * r, head[1] + 0.5 * r), (head[0] + 0.86 * r, head[1] + 0.5 * r)], fill=(0, 84, 159))
    draw.ellipse((head[0] - r, head[1] - r, head[0] + r, head[1] + r), fill=(0, 84, 159))
    draw.ellipse((head[0] - 0.35 * r, head[1] - 0.35 * r, head[0] + 0.35 * r, head[1] + 0.35 * r), fill=(255, 255, 255))
    return head


def generate_venue_map(
    truth: WorldTruth, rng: np.random.Generator, d: MapDistortion, out_png: Path | None = None,
    extra_names: tuple[str, ...] = ("Pop-up Store", "Kiosk 12", "快閃店"),
) -> VenueMap:
    """The distorted venue map (frame "image", pixels) and, with ``out_png``, its picture."""
    from shapely.geometry import Polygon

    xs = [p[0] for ring in truth.walkable for p in ring]
    ys = [p[1] for ring in truth.walkable for p in ring]
    warp = MapWarp((min(xs), min(ys), max(xs), max(ys)), rng, d)
    shops = [s for s in truth.shops if rng.random() >= d.drop_rate]
    positions = warp(np.array([Polygon(s.polygon).representative_point().coords[0] for s in shops]))
    positions += rng.normal(0, d.jitter_px, positions.shape)
    names = [s.name for s in shops]
    ids = [s.id for s in shops]
    for k in range(d.extra_labels):  # labels of shops that are not (or no longer) there
        idx = int(rng.integers(len(truth.walkable[0])))
        positions = np.vstack([positions, warp(np.array([truth.walkable[0][idx]]))])
        names.append(extra_names[k % len(extra_names)])
        ids.append(f"extra{k}")
    img = Image.new("RGB", warp.size, (242, 242, 242))
    draw = ImageDraw.Draw(img)
    for ring in truth.walkable:
        draw.polygon([tuple(p) for p in warp(np.array(ring))], fill=(229, 230, 232), outline=(214, 215, 218))
    for s in truth.shops:
        draw.polygon([tuple(p) for p in warp(np.array(s.polygon))], fill=(236, 234, 228), outline=(220, 218, 212))
    font_path = cjk_font_path()
    font = ImageFont.truetype(font_path, 30) if font_path else ImageFont.load_default()
    r = 16.0
    landmarks = []
    for k, (lid, name, (x, y)) in enumerate(zip(ids, names, positions)):
        x = float(np.clip(x, 40, warp.size[0] - 40))
        y = float(np.clip(y, 70, warp.size[1] - 10))
        head = _pin(draw, (x, y), r)
        tw = draw.textlength(name, font=font)
        left = x + tw + 2 * r + 10 > warp.size[0]
        tx = head[0] - r - 8 - tw if left else head[0] + r + 8
        draw.text((tx, head[1]), name, font=font, fill=(20, 20, 20), anchor="lm", stroke_width=3, stroke_fill=(255, 255, 255))
        bx0, by0, bx1, by1 = draw.textbbox((tx, head[1]), name, font=font, anchor="lm")
        landmarks.append(Landmark(lid, name, (round(x, 2), round(y, 2)), (bx0, by0, bx1, by1)))
    if out_png is not None:
        img.save(out_png)
    return VenueMap(
        landmarks=tuple(landmarks), frame="image", source=f"generated:{truth.name}",
        image=str(out_png) if out_png else None, image_size=warp.size,
        attribution=truth.attribution, meta={"generator": "sim-mall", "distortion": d.__dict__},
    )
