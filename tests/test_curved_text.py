"""Curved text: fragments chained into lines, arcs straightened, arched sign names read whole."""

from __future__ import annotations

from dataclasses import replace

import cv2
import numpy as np
import pytest
from rapidfuzz.distance import Levenshtein

from sigframe import default_registry
from sigframe_plugins.spotters.curved import (
    arc_unwarp,
    chain_bend,
    chain_fragments,
    confident_chars,
    kernel_bend,
    upright_quad,
)

REG = default_registry()


def _rotated_box(cx: float, cy: float, length: float, height: float, deg: float) -> np.ndarray:
    return cv2.boxPoints(((cx, cy), (length, height), deg)).astype(np.float32)


def _arc_fragments(count: int, radius: float = 200.0, span_deg: float = 120.0, height: float = 30.0):
    """Boxes tangent to an arc over a circle (text set on top of it), left to right."""
    angles = np.radians(np.linspace(-span_deg / 2, span_deg / 2, 2 * count + 1)[1::2])
    length = radius * np.radians(span_deg) / count * 0.95  # a little gap between the pieces
    return [
        _rotated_box(320 + radius * np.sin(a), 300 - radius * np.cos(a), length, height, np.degrees(a)) for a in angles
    ]


def test_fragments_along_an_arc_chain_in_reading_order_whatever_order_they_come_in():
    boxes = _arc_fragments(4)
    order = [2, 0, 3, 1]
    chains = chain_fragments(np.stack([boxes[k] for k in order]))
    assert [[order[i] for i in chain] for chain in chains] == [[0, 1, 2, 3]]


def test_stacked_lines_far_boxes_odd_heights_and_columns_do_not_chain():
    line = _rotated_box(200, 100, 160, 30, 0)
    below = _rotated_box(200, 140, 160, 30, 0)  # the next line of a two-line sign: no end meets a start
    far = _rotated_box(420, 100, 100, 30, 0)  # 100 px (over 3 heights) after the line's end
    tiny = _rotated_box(305, 100, 40, 12, 0)  # a small tag right after the line: 2.5x smaller
    column = _rotated_box(300, 300, 200, 40, 90)  # vertical CJK
    column2 = _rotated_box(300, 520, 200, 40, 90)
    assert chain_fragments(np.stack([line, below, far, tiny, column, column2])) == []
    after = _rotated_box(310, 102, 40, 28, 3)
    assert chain_fragments(np.stack([after, line])) == [[1, 0]]


def test_upright_quad_runs_left_to_right_then_down():
    points = np.concatenate(_arc_fragments(3))
    q = upright_quad(points)
    assert q[1, 0] > q[0, 0] and q[3, 1] > q[0, 1]  # first side rightwards, second downwards
    assert np.linalg.norm(q[1] - q[0]) > np.linalg.norm(q[3] - q[0])
    inside = [cv2.pointPolygonTest(q.reshape(-1, 1, 2), tuple(map(float, p)), True) >= -1 for p in points]
    assert all(inside)


@pytest.mark.parametrize("arched_up", [True, False])
def test_arc_unwarp_straightens_a_band_drawn_along_its_arc(arched_up):
    h, w, sagitta = 100, 300, 0.6
    crop = np.zeros((h, w, 3), np.uint8)
    thickness = h * (1 - sagitta)
    x = np.arange(w, dtype=float)
    u = 2 * x / (w - 1) - 1
    centre = thickness / 2 + sagitta * h * u**2 if arched_up else h - thickness / 2 - sagitta * h * u**2
    for xi, yi in zip(x, centre):  # a thin bright line along the centre
        cv2.circle(crop, (int(xi), int(round(yi))), 2, (255, 255, 255), -1)
    flat = arc_unwarp(crop, sagitta, arched_up)[..., 0].astype(float)
    rows = flat.shape[0]
    peak = flat[:, 5:-5].argmax(axis=0)  # each column's brightest row: the line, now straight
    assert np.all(np.abs(peak - (rows - 1) / 2) <= 2)
    assert flat.shape[1] > w  # one column a pixel of arc length: the arc is longer than the crop
    bent = arc_unwarp(crop, 0.3, arched_up)[..., 0].astype(float)
    assert np.ptp(bent[:, 5:-5].argmax(axis=0)) > 10  # the wrong arc leaves it bent


def test_confident_chars_weighs_length_by_confidence():
    assert confident_chars("Go Sport", 0.5) == pytest.approx(3.5)
    assert confident_chars("", 0.9) == 0.0


@pytest.fixture(scope="module")
def arched_signs():
    from sigframe_plugins.environments.sim_mall.signs import render_sign, sample_style

    out = []
    for name, seed in (("Maison du Monde", 0), ("Bibliothèque Kateb Yacine", 3), ("Maison du Monde", 1)):
        rng = np.random.default_rng(seed)
        style = replace(sample_style(rng, name), layout="arched", material="painted")
        img = render_sign(name, style, rng)
        scale = min(120 / img.shape[0], 600 / img.shape[1])
        small = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        frame = np.full((480, 640, 3), 128, np.uint8)
        frame[100 : 100 + small.shape[0], 10 : 10 + small.shape[1]] = small
        out.append((name, frame))
    return out


def _best_similarity(regions, name: str) -> float:
    fold = name.casefold().replace(" ", "")
    return max(
        (Levenshtein.normalized_similarity(r.text.casefold().replace(" ", ""), fold) for r in regions), default=0
    )


def test_arched_sign_names_are_read_whole_with_arc_regions(arched_signs):
    plain = REG.build("spotter", "ppocr", zoom_regions=3)
    arcs = REG.build("spotter", "ppocr", zoom_regions=3, arc_regions=3)
    before = [_best_similarity(plain.spot(frame), name) for name, frame in arched_signs]
    after = [_best_similarity(arcs.spot(frame), name) for name, frame in arched_signs]
    assert max(before) < 0.7  # a squat box around the arc, or fragments of it
    assert min(after) >= 0.85, after


def test_arc_regions_leave_straight_text_as_it_was():
    """Short straight names are squat boxes too, but their text kernels do not bend: none is tried along arcs
    (with arc_max_score 1 every one is a candidate), and the regions are the same as without the option."""
    from sigframe_plugins.generators import _plain_render

    frame = np.full((480, 640, 3), 200, np.uint8)
    for k, name in enumerate(("CHIMAC", "Zara", "Fnac")):
        img = np.asarray(_plain_render(name, 40, fg=(250, 250, 250), bg=(30, 60, 90)))
        frame[40 + 140 * k : 40 + 140 * k + img.shape[0], 60 : 60 + img.shape[1]] = img
    plain = REG.build("spotter", "ppocr")
    arcs = REG.build("spotter", "ppocr", arc_regions=3, arc_max_score=1.0)
    tried = []
    real = arcs._best_arc
    arcs._best_arc = lambda crop, bend: tried.append(bend) or real(crop, bend)
    a, b = plain.spot(frame), arcs.spot(frame)
    assert tried == [] and len(a) == 3
    assert [(r.text, r.score) for r in a] == [(r.text, r.score) for r in b]
    assert all(np.array_equal(x.feature, y.feature) for x, y in zip(a, b))


def test_kernel_bend_tells_an_arc_from_a_straight_or_slanted_line():
    h, w = 100, 240
    u = np.linspace(-1, 1, w)
    for centre, expected in (
        (60 - 0 * u, 0),  # straight
        (50 + 20 * u, 0),  # slanted (seen askew): still straight
        (30 + 40 * u**2, 1),  # ends low: text over a circle
        (80 - 40 * u**2, -1),  # ends high
    ):
        kernel = np.zeros((h, w), np.uint8)
        for x, y in enumerate(centre):
            kernel[int(y) - 8 : int(y) + 8, x] = 1  # a kernel 16 px thick
        assert kernel_bend(kernel) == expected
    assert kernel_bend(np.zeros((h, w), np.uint8)) == 0  # no kernel


def test_chain_bend_follows_the_turn_of_its_fragments():
    boxes = np.stack(_arc_fragments(4))
    assert chain_bend(boxes) == 1  # over a circle: the text turns down
    mirrored = boxes.copy()
    mirrored[..., 1] = 600 - mirrored[..., 1]  # under a circle (a smile): it turns up
    order = chain_fragments(mirrored)[0]
    assert chain_bend(mirrored[order]) == -1
    straight = np.stack([_rotated_box(100 + 110 * k, 100 + 5 * k, 100, 30, 2.6) for k in range(3)])
    assert chain_bend(straight) == 0


def _large_arched_sign(name: str, seed: int) -> np.ndarray:
    """An arched sign across most of a frame, as from 3 m: its box's rectangle is mostly the arc's empty middle."""
    from sigframe_plugins.environments.sim_mall.signs import render_sign, sample_style

    rng = np.random.default_rng(seed)
    img = render_sign(name, replace(sample_style(rng, name), layout="arched", material="painted"), rng)
    scale = 540 / img.shape[1]
    small = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)[:460]
    frame = np.full((480, 640, 3), 90, np.uint8)
    frame[20 : 20 + small.shape[0], 50 : 50 + small.shape[1]] = small
    return frame


def test_a_large_arched_name_keeps_its_box_when_the_detector_scores_inside_the_text():
    """DB's fast box score averages the probability over the box's bounding rectangle: for a large arc that is
    mostly empty, so the box is dropped; scored inside the text's contour (det_score_mode slow) it is kept, and
    read along its arc."""
    fast = REG.build("spotter", "ppocr", zoom_regions=3, arc_regions=3)
    slow = REG.build("spotter", "ppocr", zoom_regions=3, arc_regions=3, det_score_mode="slow")
    for name, seed in (("Go Sport Grenoble Grand-place", 0), ("Go Sport Grenoble Grand-place", 2)):
        frame = _large_arched_sign(name, seed)
        assert _best_similarity(fast.spot(frame), name) < 0.5
        assert _best_similarity(slow.spot(frame), name) >= 0.85
