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
    shown: frozenset[str] | None = None  # ids of the shops the map shows (None: every shop)


class MapWarp:
    """world (m) -> map (px): a smooth warp, then a similarity fitted to the picture."""

    def __init__(
        self,
        fit_points: np.ndarray,
        rng: np.random.Generator,
        d: MapDistortion,
        labels: np.ndarray | None = None,
        label_gap_px: float = 110.0,
        max_width_px: int = 4000,
    ) -> None:
        fit_points = np.asarray(fit_points, dtype=float)
        lo, hi = fit_points.min(axis=0), fit_points.max(axis=0)
        extent = float(max(hi[0] - lo[0], hi[1] - lo[1], 1.0))
        self.bumps_c = (lo + hi) / 2 + rng.uniform(-0.5, 0.5, (4, 2)) * extent
        self.bumps_a = rng.normal(0, d.warp * extent, (4, 2))
        self.sigma = 0.35 * extent
        self.theta = math.radians(rng.uniform(-d.rotation_deg, d.rotation_deg))
        self.scale, self.offset = 1.0, np.zeros(2)
        raw = self(fit_points)  # scale 1, no offset: fit the picture around it
        rlo, rhi = raw.min(axis=0), raw.max(axis=0)
        margin = 0.1
        span = max(rhi[0] - rlo[0], 1e-6)
        width = d.width_px
        if labels is not None and len(labels) > 1:  # dense venues get a bigger picture, as real maps zoom
            raw_labels = self(labels)
            nn = np.sort(np.linalg.norm(raw_labels[:, None] - raw_labels[None], axis=2), axis=1)[:, 1]
            width = int(
                np.clip(
                    label_gap_px / max(float(np.median(nn)), 1e-6) * span / (1 - 2 * margin), d.width_px, max_width_px
                )
            )
        self.scale = width * (1 - 2 * margin) / span
        height = int((rhi[1] - rlo[1]) * self.scale / (1 - 2 * margin)) + 1
        self.size = (width, max(height, int(0.4 * width)))
        self.offset = np.array([width * margin, (self.size[1] - (rhi[1] - rlo[1]) * self.scale) / 2]) - rlo * self.scale

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        diff = pts[:, None, :] - self.bumps_c[None]
        warped = pts + np.exp(-np.sum(diff**2, axis=2) / (2 * self.sigma**2)) @ self.bumps_a
        c, s = math.cos(self.theta), math.sin(self.theta)
        x = c * warped[:, 0] - s * warped[:, 1]
        y = -(s * warped[:, 0] + c * warped[:, 1])  # image y points down
        return np.stack([x, y], axis=1) * self.scale + self.offset


def _pin(draw: ImageDraw.ImageDraw, tip: tuple[float, float], r: float) -> tuple[float, float]:
    x, y = tip
    head = (x, y - 2.1 * r)
    draw.ellipse((head[0] - r - 2, head[1] - r - 2, head[0] + r + 2, head[1] + r + 2), fill=(255, 255, 255))
    draw.polygon(
        [(x, y), (head[0] - 0.86 * r, head[1] + 0.5 * r), (head[0] + 0.86 * r, head[1] + 0.5 * r)], fill=(0, 84, 159)
    )
    draw.ellipse((head[0] - r, head[1] - r, head[0] + r, head[1] + r), fill=(0, 84, 159))
    draw.ellipse((head[0] - 0.35 * r, head[1] - 0.35 * r, head[0] + 0.35 * r, head[1] + 0.35 * r), fill=(255, 255, 255))
    return head


def spread_selection(points: np.ndarray, k: int, rng: np.random.Generator) -> list[int]:
    """``k`` indices of ``points`` spread over them: a random first one, then farthest-point sampling.

    Ties are broken at random, so the choice depends on the seed only."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if not 1 <= k <= len(points):
        raise ValueError(f"cannot choose {k} of {len(points)} points")
    chosen = [int(rng.integers(len(points)))]
    nearest = np.linalg.norm(points - points[chosen[0]], axis=1)
    jitter = rng.uniform(0, 1e-6, len(points))  # seeded tie-breaking
    nearest[chosen[0]] = -np.inf
    while len(chosen) < k:
        nxt = int(np.argmax(nearest + jitter))
        chosen.append(nxt)
        nearest = np.minimum(nearest, np.linalg.norm(points - points[nxt], axis=1))
        nearest[chosen] = -np.inf  # each point once, even where points coincide
    return sorted(chosen)


def generate_venue_map(
    truth: WorldTruth,
    rng: np.random.Generator,
    d: MapDistortion,
    out_png: Path | None = None,
    extra_names: tuple[str, ...] = ("Pop-up Store", "Kiosk 12", "快閃店"),
) -> VenueMap:
    """The distorted venue map (frame "image", pixels) and, with ``out_png``, its picture."""
    from shapely.geometry import Polygon

    centres = np.array([Polygon(s.polygon).representative_point().coords[0] for s in truth.shops])
    warp = MapWarp(np.array([p for ring in truth.walkable for p in ring]), rng, d, labels=centres)
    keep = [rng.random() >= d.drop_rate and (d.shown is None or s.id in d.shown) for s in truth.shops]
    shops = [s for s, k in zip(truth.shops, keep) if k]
    positions = warp(centres[np.array(keep, dtype=bool)]) if shops else np.zeros((0, 2))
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
    font = ImageFont.truetype(font_path, 38) if font_path else ImageFont.load_default()
    r = 18.0
    # pins first, then labels placed where they collide with no pin or label
    tips = [(float(np.clip(x, 40, warp.size[0] - 40)), float(np.clip(y, 80, warp.size[1] - 10))) for x, y in positions]
    heads = [_pin(draw, tip, r) for tip in tips]
    taken = [(hx - r - 3, hy - r - 3, hx + r + 3, tip[1] + 1) for (hx, hy), tip in zip(heads, tips)]
    landmarks = []
    for lid, name, tip, (hx, hy) in zip(ids, names, tips, heads):
        tw = draw.textlength(name, font=font)
        th = font.size * 1.2
        width = warp.size[0]
        centred = float(np.clip(hx - tw / 2, 2, width - tw - 2))
        options = [  # right, left, above, below the pin (anchor: left-middle)
            (hx + r + 8, hy),
            (hx - r - 8 - tw, hy),
            (centred, hy - r - th / 2 - 6),
            (centred, tip[1] + th / 2 + 4),
        ]

        def box(o, tw=tw, th=th):
            return (o[0], o[1] - th / 2, o[0] + tw, o[1] + th / 2)

        def clash(b):
            inside = b[0] >= 0 and b[1] >= 0 and b[2] <= warp.size[0] and b[3] <= warp.size[1]
            overlap = sum(
                max(0, min(b[2], t[2]) - max(b[0], t[0])) * max(0, min(b[3], t[3]) - max(b[1], t[1])) for t in taken
            )
            return overlap + (0 if inside else 1e9)

        tx, ty = min(options, key=lambda o: clash(box(o)))
        draw.text(
            (tx, ty), name, font=font, fill=(20, 20, 20), anchor="lm", stroke_width=3, stroke_fill=(255, 255, 255)
        )
        bbox = draw.textbbox((tx, ty), name, font=font, anchor="lm")
        taken.append(box((tx, ty)))
        landmarks.append(Landmark(lid, name, (round(tip[0], 2), round(tip[1], 2)), tuple(float(v) for v in bbox)))
    if out_png is not None:
        img.save(out_png)
    return VenueMap(
        landmarks=tuple(landmarks),
        frame="image",
        source=f"generated:{truth.name}",
        image=str(out_png) if out_png else None,
        image_size=warp.size,
        attribution=truth.attribution,
        meta={"generator": "sim-mall", "distortion": d.__dict__},
    )
