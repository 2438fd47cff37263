"""Reading a venue map from an image (paper IV-A: "landmark names detected by an OCR model").

The names are read with PP-OCRv6. Maps like the paper's (Google My Maps) mark
each landmark with a pin whose tip is the landmark's position and whose label is
printed beside it; where pins are found each name is assigned to one pin
(Hungarian assignment on label-to-pin-head distance, gated by the label's text
height), otherwise the label centre is the position. Text that is not a
landmark name (map UI, attributions, numbers, labels with no pin) is dropped,
and every drop is logged with its reason.
"""

from __future__ import annotations

import logging
import math
import re
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from rapidfuzz import fuzz
from scipy.optimize import linear_sum_assignment

from ..errors import VenueMapError
from ..imageio import read_image_bgr
from ..ocr import OcrText, rapidocr_engine, read_text
from .model import Landmark, VenueMap

log = logging.getLogger(__name__)

# Text a web-map screenshot shows that is never a landmark name.
DEFAULT_EXCLUDE = (
    "Google",
    "Google My Maps",
    "Map data",
    "Keyboard shortcuts",
    "Terms",
    "Report a map error",
    "OpenStreetMap",
    "Leaflet",
    "Mapbox",
)


@dataclass(frozen=True)
class Pin:
    """A map marker: the centre and radius of its round head, and its tip."""

    head: tuple[float, float]
    radius: float
    tip: tuple[float, float]
    hue: float


@dataclass(frozen=True)
class ImageMapOptions:
    min_score: float = 0.6
    pins: bool = True
    min_saturation: int = 80  # 0-255, OpenCV HSV
    min_value: int = 50
    max_label_distance: float = 3.0  # label-to-pin-head gap, in label text heights
    keep_unpinned: bool = False
    exclude: Sequence[str] = DEFAULT_EXCLUDE
    det_limit_side_len: int = 1600  # the short side is upscaled to it: small map labels need it
    det_limit_type: str = "min"


def detect_pins(image_bgr: np.ndarray, text_height: float | None, opts: ImageMapOptions) -> list[Pin]:
    """Find teardrop/round markers: saturated blobs whose heads are discs of about text size.

    Touching pins (one blob) are split at the maxima of the distance transform,
    one per head; each head's tip is its farthest blob pixel.
    """
    hsv = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2HSV)
    mask = ((hsv[..., 1] >= opts.min_saturation) & (hsv[..., 2] >= opts.min_value)).astype(np.uint8)
    mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    if text_height is None:  # no labels to size by: accept a broad range of marker sizes
        r_lo, r_hi = 3.0, max(image_bgr.shape[:2]) / 10.0
    else:
        r_lo, r_hi = 0.2 * text_height, 2.5 * text_height
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    # (head x, head y, radius, hue, owned pixels) per marker head, image coordinates
    heads: list[tuple[float, float, float, float, np.ndarray, bool]] = []
    for k in range(1, n):
        x, y, w, h, area = stats[k]
        if area < math.pi * r_lo**2 or w < 2 * r_lo or h < 2 * r_lo:
            continue
        blob = (labels[y : y + h, x : x + w] == k).astype(np.uint8)
        filled = _fill_holes(blob)
        dt = cv2.distanceTransform(np.pad(filled, 1), cv2.DIST_L2, 5)[1:-1, 1:-1]
        r_max = float(dt.max())
        if not r_lo <= r_max <= r_hi:
            continue
        centres = _disc_centres(dt, r_max)
        # a marker is a disc plus at most a tail: reject long bars and large areas
        if filled.sum() > len(centres) * 3.5 * math.pi * r_max**2:
            continue
        hue = float(np.median(hsv[y : y + h, x : x + w, 0][blob > 0]))
        ys, xs = np.nonzero(filled)
        pts = np.stack([xs + x, ys + y], axis=1).astype(float)
        c_abs = np.asarray(centres) + (x, y)
        owner = np.argmin(np.linalg.norm(pts[:, None, :] - c_abs[None, :, :], axis=2), axis=1)
        for hi, (cx, cy) in enumerate(centres):
            heads.append((cx + x, cy + y, float(dt[int(cy), int(cx)]), hue, pts[owner == hi], len(centres) == 1))
    # Markers of one map point the same way. Take that direction from the
    # markers that stand alone, then put each tip at the owned pixel farthest
    # along it, which stays right for markers that overlap one another.
    alone = [
        own[np.argmax(np.linalg.norm(own - (hx, hy), axis=1))] - (hx, hy)
        for hx, hy, _, _, own, single in heads
        if single
    ]
    units = [v / np.linalg.norm(v) for v in alone if np.linalg.norm(v) > 0]
    direction = np.sum(units, axis=0) if units else np.array([0.0, 1.0])
    direction = direction / (np.linalg.norm(direction) or 1.0)
    pins = []
    for hx, hy, hr, hue, own, _ in heads:
        tip = own[np.argmax((own - (hx, hy)) @ direction)]
        pins.append(Pin((hx, hy), hr, (float(tip[0]), float(tip[1])), hue))
    return _consistent_hue(pins)


def _fill_holes(blob: np.ndarray) -> np.ndarray:
    contours, _ = cv2.findContours(blob, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    filled = np.zeros_like(blob)
    cv2.drawContours(filled, contours, -1, 1, thickness=cv2.FILLED)
    return filled


def _disc_centres(dt: np.ndarray, r_max: float) -> list[tuple[float, float]]:
    """Local maxima of the distance transform that are nearly as deep as the deepest."""
    size = max(3, int(round(r_max)) | 1)
    peaks = (dt >= 0.75 * r_max) & (dt >= cv2.dilate(dt, np.ones((size, size), np.uint8)) - 1e-6)
    ys, xs = np.nonzero(peaks)
    order = np.argsort(-dt[ys, xs])
    kept: list[tuple[float, float]] = []
    for i in order:
        p = (float(xs[i]), float(ys[i]))
        if all(math.dist(p, q) >= 1.2 * r_max for q in kept):
            kept.append(p)
    return kept


def _consistent_hue(pins: list[Pin]) -> list[Pin]:
    """Keep the markers of the dominant colour: a map uses one pin style per layer."""
    if len(pins) < 3:
        return pins
    hues = np.array([p.hue for p in pins])  # OpenCV hue: 0-180, circular
    votes = [np.sum(np.minimum(np.abs(hues - h), 180 - np.abs(hues - h)) <= 12) for h in hues]
    ref = hues[int(np.argmax(votes))]
    return [p for p in pins if min(abs(p.hue - ref), 180 - abs(p.hue - ref)) <= 12]


def _normalise(text: str) -> str:
    text = unicodedata.normalize("NFKC", text)
    return " ".join(text.split())


def _reject_reason(t: OcrText, text: str, opts: ImageMapOptions) -> str | None:
    if t.score < opts.min_score:
        return f"OCR score {t.score:.2f} < {opts.min_score}"
    if not any(ch.isalpha() for ch in text):
        return "no letters (number, symbol or punctuation)"
    if re.fullmatch(r"[\W\d_]*\d+\s*(m|km|ft|mi)\W*", text, flags=re.IGNORECASE):
        return "a scale bar"
    if text.startswith("©"):
        return "map UI text (an attribution)"
    for word in opts.exclude:
        if fuzz.ratio(text.casefold(), word.casefold()) >= 90:
            return f"map UI text ({word!r})"
    return None


def _box_gap(box: tuple[float, float, float, float], point: tuple[float, float]) -> float:
    x0, y0, x1, y1 = box
    dx = max(x0 - point[0], 0.0, point[0] - x1)
    dy = max(y0 - point[1], 0.0, point[1] - y1)
    return math.hypot(dx, dy)


def parse_venue_image(path: str | Path, opts: ImageMapOptions = ImageMapOptions()) -> VenueMap:
    """Read the landmark names and positions off a venue-map image."""
    image = read_image_bgr(path, what="venue-map image")
    height, width = image.shape[:2]
    engine = rapidocr_engine(det_limit_side_len=opts.det_limit_side_len, det_limit_type=opts.det_limit_type)
    texts = read_text(image, engine)
    if not texts:
        raise VenueMapError(f"{path}: no text found on the map, so no landmark names")

    kept: list[tuple[OcrText, str]] = []
    dropped: list[str] = []
    for t in texts:
        text = _normalise(t.text)
        reason = _reject_reason(t, text, opts)
        if reason:
            dropped.append(f"{text!r}: {reason}")
        else:
            kept.append((t, text))
    text_height = float(np.median([t.height for t, _ in kept])) if kept else None
    pins = detect_pins(image, text_height, opts) if opts.pins else []
    # text printed inside a marker (e.g. a number on a pin) is not a label
    inside = [(t, s) for t, s in kept if any(math.dist(t.centre, p.head) < p.radius for p in pins)]
    for _, s in inside:
        dropped.append(f"{s!r}: inside a map pin")
    kept = [(t, s) for t, s in kept if all(t is not u for u, _ in inside)]

    landmarks: list[Landmark] = []
    if pins and kept:
        cost = np.array([[_box_gap(t.box, p.head) - p.radius for p in pins] for t, _ in kept], dtype=float)
        cost = np.maximum(cost, 0.0) / np.array([[max(t.height, 1.0)] for t, _ in kept])
        gated = np.where(cost <= opts.max_label_distance, cost, 1e6)
        rows, cols = linear_sum_assignment(gated)
        assigned = {r: c for r, c in zip(rows, cols) if gated[r, c] < 1e6}
        for i, (t, s) in enumerate(kept):
            if i in assigned:
                pin = pins[assigned[i]]
                landmarks.append(_landmark(len(landmarks), s, pin.tip, t))
            elif opts.keep_unpinned:
                landmarks.append(_landmark(len(landmarks), s, t.centre, t))
            else:
                dropped.append(f"{s!r}: no map pin within {opts.max_label_distance} text heights")
        for j, pin in enumerate(pins):
            if j not in assigned.values():
                log.info("%s: pin at (%.0f, %.0f) has no label; ignored", path, *pin.tip)
    else:
        for t, s in kept:
            landmarks.append(_landmark(len(landmarks), s, t.centre, t))
    for line in dropped:
        log.info("%s: dropped text %s", path, line)
    if not landmarks:
        detail = "; ".join(dropped[:5]) + (" ..." if len(dropped) > 5 else "")
        raise VenueMapError(f"{path}: no landmark names found (text dropped: {detail})")
    return VenueMap(
        landmarks=tuple(landmarks),
        frame="image",
        source=str(path),
        image=str(Path(path).resolve()),
        image_size=(width, height),
        meta={"reader": "image", "pins": len(pins), "dropped_text": dropped},
    )


def _landmark(index: int, name: str, position: tuple[float, float], t: OcrText) -> Landmark:
    return Landmark(
        id=f"L{index:03d}",
        name=name,
        position=(round(float(position[0]), 2), round(float(position[1]), 2)),
        label_box=tuple(round(v, 1) for v in t.box),
        score=round(t.score, 4),
    )
