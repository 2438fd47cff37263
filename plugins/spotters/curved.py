"""Curved text for the PP-OCR spotter (beyond the paper): arched signs read along their arc.

PP-OCR's detector boxes text with rotated rectangles. An arched line (a name set
on an arc, common on shop signs) then comes back either as one squat box around
the whole arc, whose upright crop the recogniser misreads, or as fragments along
the arc, each read as a piece of the name. Here:

- :func:`chain_fragments` links boxes end to end (similar height and direction,
  a gap of at most 1.5 text heights) into the lines they came from;
- :func:`kernel_bend` and :func:`chain_bend` tell whether a box's text, or a
  chain, bends like an arc (straight text is never tried);
- :func:`arc_unwarp` straightens a crop along a parabolic centre line (the
  shape an arc of up to about 120 degrees takes), sampling along its normals so
  the glyphs the arc turned stand upright again;
- the spotter tries a few arcs on a bending box or a chain's union and keeps
  the reading with the most confident characters. An arched name the detector
  drops altogether (its rectangle mostly empty) needs ``det_score_mode: slow``.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

# Sagittas of the arcs tried: the centre line's drop from its middle to its ends, as a share of the crop's
# height. An arc of 120 degrees over a crop holding it has about 0.6; 0.35 and 0.8 bracket flatter or
# taller ones. A first round tries these, a second one halfway to their neighbours around the best.
ARC_SAGITTAS = (0.35, 0.6, 0.8)
# A box bends when its text kernel's centre line drops this many kernel thicknesses from its middle to its
# ends (straight text: about 0; names set on an arc over a squat box: 0.6-1.4); a chain when its fragments
# turn by this many degrees from first to last.
KERNEL_BEND = 0.5
CHAIN_TURN_DEG = 15.0


@dataclass(frozen=True)
class _Box:
    centre: np.ndarray
    direction: np.ndarray  # unit vector along the text, pointing right (x >= 0)
    length: float
    height: float

    @property
    def start(self) -> np.ndarray:
        return self.centre - self.direction * self.length / 2

    @property
    def end(self) -> np.ndarray:
        return self.centre + self.direction * self.length / 2


def _box(quad: np.ndarray) -> _Box:
    (cx, cy), (w, h), angle = cv2.minAreaRect(quad.reshape(-1, 2).astype(np.float32))
    theta = np.radians(angle)
    u = np.array([np.cos(theta), np.sin(theta)])  # along the rectangle's first side (length w)
    if h > w:
        u, w, h = np.array([-u[1], u[0]]), h, w
    if u[0] < 0 or (u[0] == 0 and u[1] < 0):
        u = -u
    return _Box(np.array([cx, cy]), u, float(w), float(h))


def chain_fragments(
    quads: np.ndarray, max_gap: float = 1.5, max_height_ratio: float = 1.8, max_turn_deg: float = 75.0
) -> list[list[int]]:
    """Indices of boxes that continue one another, each chain in reading order (left to right).

    Box b continues box a when its start lies within ``max_gap`` mean text heights of a's end, it lies
    ahead of a, their heights differ by at most ``max_height_ratio`` and their directions by at most
    ``max_turn_deg``. Near-vertical boxes (CJK columns, more than 70 degrees from horizontal) are left out.
    Links are taken shortest gap first, one onward and one back per box, so chains never branch.
    """
    boxes = [_box(q) for q in quads]
    upright = np.cos(np.radians(70.0))
    links = []
    for a, ba in enumerate(boxes):
        if ba.direction[0] < upright or ba.height <= 0:
            continue
        for b, bb in enumerate(boxes):
            if a == b or bb.direction[0] < upright or bb.height <= 0:
                continue
            if max(ba.height, bb.height) > max_height_ratio * min(ba.height, bb.height):
                continue
            if float(ba.direction @ bb.direction) < np.cos(np.radians(max_turn_deg)):
                continue
            if float((bb.centre - ba.centre) @ ba.direction) <= 0:
                continue
            gap = float(np.linalg.norm(bb.start - ba.end)) / ((ba.height + bb.height) / 2)
            if gap <= max_gap:
                links.append((gap, a, b))
    onward, back = {}, {}
    for _, a, b in sorted(links):
        if a not in onward and b not in back:
            onward[a], back[b] = b, a
    chains = []
    for first in sorted(set(onward) - set(back)):
        chain = [first]
        while chain[-1] in onward:
            chain.append(onward[chain[-1]])
        chains.append(chain)
    return chains


def upright_quad(points: np.ndarray) -> np.ndarray:
    """The smallest rotated rectangle around ``points``, as a quadrilateral clockwise from the top-left of its
    text: its first side runs along the longer axis, left to right, and its second one downwards."""
    box = _box(points)
    u = box.direction
    v = np.array([-u[1], u[0]])  # u turned a quarter clockwise on screen (y points down)
    half_l, half_h = u * box.length / 2, v * box.height / 2
    c = box.centre
    return np.array([c - half_l - half_h, c + half_l - half_h, c + half_l + half_h, c - half_l + half_h], np.float32)


def arc_unwarp(crop: np.ndarray, sagitta: float, arched_up: bool = True, samples: int = 128) -> np.ndarray:
    """``crop`` straightened along a parabolic centre line that drops ``sagitta`` of the crop's height from its
    middle to its ends (``arched_up``: the ends low, as text over a circle; else the ends high).

    The text band is what the drop leaves of the height; the output samples it along the normals of the
    centre line, at one output column per pixel of arc length."""
    h, w = crop.shape[:2]
    drop = sagitta * h
    thickness = max(2.0, h - drop)
    x = np.linspace(0.0, w - 1.0, samples)
    u = 2.0 * x / max(w - 1.0, 1.0) - 1.0
    y = thickness / 2 + drop * u**2 if arched_up else h - thickness / 2 - drop * u**2
    slope = np.gradient(y, x)
    arc = np.r_[0.0, np.cumsum(np.hypot(np.diff(x), np.diff(y)))]
    columns = max(8, int(round(arc[-1])))
    s = np.linspace(0.0, arc[-1], columns)
    px, py, dy = np.interp(s, arc, x), np.interp(s, arc, y), np.interp(s, arc, slope)
    norm = np.hypot(1.0, dy)
    nx, ny = -dy / norm, 1.0 / norm
    rows = np.linspace(-0.55 * thickness, 0.55 * thickness, max(8, int(round(1.1 * thickness))))
    map_x = (px[None, :] + rows[:, None] * nx[None, :]).astype(np.float32)
    map_y = (py[None, :] + rows[:, None] * ny[None, :]).astype(np.float32)
    return cv2.remap(crop, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def kernel_bend(kernel: np.ndarray) -> int:
    """Whether a box's text kernel (the detector's binarised probability map, rectified like the box) bends
    like an arc: 1 with its ends low (text over a circle), -1 with its ends high, 0 straight or too sparse.

    The centre of each column holding kernel is fitted as a + b u + c u^2 (u from -1 to 1 across the box; b
    absorbs a slant); it bends when |c| reaches KERNEL_BEND times the kernel's median column thickness."""
    if kernel is None or kernel.ndim != 2 or kernel.shape[1] < 3:
        return 0
    w = kernel.shape[1]
    columns = np.flatnonzero(kernel.any(axis=0))
    if len(columns) < max(3, w // 2):
        return 0
    rows = [np.flatnonzero(kernel[:, c]) for c in columns]
    centre = np.array([(r[0] + r[-1]) / 2 for r in rows])
    thickness = float(np.median([r[-1] - r[0] + 1 for r in rows]))
    u = 2.0 * columns / (w - 1.0) - 1.0
    (_, _, c), *_ = np.linalg.lstsq(np.stack([np.ones_like(u), u, u**2], axis=1), centre, rcond=None)
    return int(np.sign(c)) if abs(c) >= KERNEL_BEND * thickness else 0


def chain_bend(quads: np.ndarray) -> int:
    """Whether a chain of boxes (in reading order) turns like an arc: 1 turning down (the ends low), -1 up,
    0 straight (under CHAIN_TURN_DEG from its first box to its last)."""
    first, last = _box(quads[0]).direction, _box(quads[-1]).direction
    turn = np.degrees(np.arctan2(first[0] * last[1] - first[1] * last[0], float(first @ last)))
    return int(np.sign(turn)) if abs(turn) >= CHAIN_TURN_DEG else 0


def confident_chars(text: str, score: float) -> float:
    """How much of a reading is read with confidence: its length times its mean character confidence."""
    return len(text.replace(" ", "")) * score
