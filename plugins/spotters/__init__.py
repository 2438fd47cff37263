"""Scene-text spotters (paper IV-B, the spotter phi)."""

from __future__ import annotations

import functools
import math
from pathlib import Path
from typing import ClassVar, Literal

import cv2
import numpy as np
from pydantic import Field

from sigframe import hookimpl
from sigframe.components import Spotter
from sigframe.errors import InputError
from sigframe.registry import Params
from sigframe.types import TextRegion

from .curved import ARC_SAGITTAS, arc_unwarp, chain_bend, chain_fragments, confident_chars, kernel_bend, upright_quad

FEATURE_TENSOR = "p2o.pd_op.transpose.8.0"  # sequence features before the CTC head, [B, W/8, 120]
REC_HEIGHT = 48
REC_MODEL = "PP-OCRv6_rec_small.onnx"


def _models() -> Path:
    import rapidocr

    return Path(rapidocr.__file__).parent / "models"


@functools.lru_cache(maxsize=4)
def _sessions(threads: int, det_model: Path, spinning: bool = False):
    """PP-OCRv6 det and rec sessions; rec gets the feature tensor as an extra output."""
    import onnx
    import onnxruntime as ort

    models = _models()
    so = ort.SessionOptions()
    so.intra_op_num_threads = threads
    so.inter_op_num_threads = 1
    so.add_session_config_entry("session.intra_op.allow_spinning", "1" if spinning else "0")
    det = ort.InferenceSession(str(det_model), so, providers=["CPUExecutionProvider"])
    rec_model = onnx.load(str(models / REC_MODEL))
    rec_model.graph.output.append(onnx.helper.make_tensor_value_info(FEATURE_TENSOR, onnx.TensorProto.FLOAT, None))
    chars = next(p.value for p in rec_model.metadata_props if p.key == "character").splitlines()
    rec = ort.InferenceSession(rec_model.SerializeToString(), so, providers=["CPUExecutionProvider"])
    return det, rec, ["blank", *chars, " "]


class PPOCRSpotter(Spotter):
    """PP-OCRv6 (rapidocr wheel, onnxruntime): DB detection + SVTR recognition (paper IV-B, phi).

    The paper used ESTextSpotter; PP-OCRv6 is what ships offline here. Each
    region's feature e is its sequence features before the CTC head, averaged
    over the text's time steps and L2-normalised; ``char_probs`` is the
    time-averaged CTC posterior without blanks. Detection runs with
    ``limit_type=max`` (no upscaling of small frames: several times faster);
    ``det_precision: int8`` runs a statically quantised detector (``int8.py``),
    about 3x faster on a CPU with the same recognitions on the simulated frames
    of the README. ``zoom_regions`` detects again where the first pass left
    text-like areas without a box; ``arc_regions`` reads arched text along its
    arc (``curved.py``). Both are beyond the paper.
    """

    name: ClassVar[str] = "ppocr"

    class Params(Params):
        det_limit_side_len: int = Field(
            512,
            ge=320,
            le=4096,
            description="longest side fed to the detector (512: best recall and speed on the simulated bench)",
        )
        det_limit_type: str = Field("max", pattern="^(max|min)$")
        det_thresh: float = Field(0.3, ge=0, le=1, description="DB binarisation threshold")
        det_box_thresh: float = Field(0.5, ge=0, le=1, description="DB box score threshold")
        det_score_mode: Literal["fast", "slow"] = Field(
            "fast",
            description="DB box score: the mean probability over the box's bounding rectangle (fast) or inside "
            "the text's contour (slow: keeps arched text, whose rectangle is mostly empty; use with arc_regions)",
        )
        unclip_ratio: float = Field(1.6, gt=0, le=10)
        min_height_px: float = Field(8.0, ge=1, le=200, description="regions thinner than this are ignored")
        max_regions: int = Field(48, ge=1, le=1000, description="largest regions kept per frame")
        rec_batch: int = Field(8, ge=1, le=256)
        threads: int = Field(2, ge=1, le=256, description="onnxruntime intra-op threads")
        thread_spinning: bool = Field(
            False,
            description="let onnxruntime's idle threads spin-wait for work: a little less latency on idle cores, "
            "much less throughput when episodes share them (benchmarks/speed_spotter.py --parallel)",
        )
        det_precision: Literal["fp32", "int8"] = Field(
            "fp32", description="int8: the detector quantised after training (cached; calibration below)"
        )
        det_calibration_dir: Path | None = Field(
            None, description="int8 calibration images (your camera's frames); none: synthetic text images"
        )
        zoom_regions: int = Field(
            0,
            ge=0,
            le=32,
            description="second pass (beyond the paper): detect again, enlarged, in up to this many text-like "
            "areas of the detector's probability map that gave no box (steep, small or stylised signs; 0: off)",
        )
        zoom_prob: float = Field(0.1, gt=0, lt=1, description="probability-map level that marks a text-like area")
        zoom_min_area_px: int = Field(150, ge=1, le=100_000, description="smaller text-like areas are not zoomed")
        zoom_side_px: int = Field(448, ge=64, le=2048, description="an area is enlarged to this longest side (<= 3x)")
        arc_regions: int = Field(
            0,
            ge=0,
            le=16,
            description="curved text (beyond the paper; curved.py): up to this many boxes a frame whose text bends, "
            "and chains of boxes that continue one another, largest first, are read again straightened along arcs; "
            "the reading with the most confident characters is kept (arched shop names; 0: off)",
        )
        arc_max_score: float = Field(0.95, gt=0, le=1, description="boxes read at this mean confidence are kept")
        arc_max_aspect: float = Field(
            4.0, gt=1, le=50, description="a box longer than this many heights holds a straight line: not tried"
        )
        arc_min_height_px: float = Field(16.0, ge=1, le=1000, description="boxes thinner than this are not tried")
        arc_join_gap: float = Field(
            1.5,
            ge=0,
            le=5,
            description="boxes that continue one another within this many text heights are read as one line "
            "(0: no chains)",
        )

    def __init__(self, params=None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        from rapidocr.ch_ppocr_det.utils import DBPostProcess, DetPreProcess

        p = self.params
        self._pre = DetPreProcess(p.det_limit_side_len, p.det_limit_type, [0.5, 0.5, 0.5], [0.5, 0.5, 0.5])
        self._post = DBPostProcess(
            thresh=p.det_thresh,
            box_thresh=p.det_box_thresh,
            max_candidates=1000,
            unclip_ratio=p.unclip_ratio,
            use_dilation=True,
            score_mode=p.det_score_mode,
        )
        self._det_model = self._detector_model()
        self._det, self._rec, self._chars = _sessions(p.threads, self._det_model, p.thread_spinning)

    def _detector_model(self) -> Path:
        from .int8 import (
            calibration_files,
            digest,
            quantized_detector,
            read_calibration_images,
            synthetic_calibration_images,
        )

        p = self.params
        source = _models() / "PP-OCRv6_det_small.onnx"
        if p.det_precision == "fp32":
            return source
        if p.det_calibration_dir is None:
            calibration, calibration_id = synthetic_calibration_images, "synthetic/32/0"
        else:
            files = calibration_files(p.det_calibration_dir)
            calibration_id = "folder/" + digest(*(f.read_bytes() for f in files))
            calibration = functools.partial(read_calibration_images, files)
        return quantized_detector(source, calibration, calibration_id, lambda rgb: self._pre(_as_bgr(rgb)))

    def fingerprint_inputs(self) -> list[Path]:
        return [self._det_model, _models() / REC_MODEL]

    def detect(self, rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Quadrilaterals (N, 4, 2) and their detection scores."""
        quads, scores, _ = self._detect(rgb)
        return quads, scores

    def _detect(self, rgb: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Quadrilaterals, their scores and the DB probability map (the detector's input size)."""
        bgr = _as_bgr(rgb)
        inp = self._pre(bgr)
        if inp is None:
            return np.zeros((0, 4, 2)), np.zeros(0), None
        preds = self._det.run(None, {self._det.get_inputs()[0].name: inp})[0]
        boxes, scores = self._post(preds, bgr.shape[:2])
        if len(boxes) == 0:
            return np.zeros((0, 4, 2)), np.zeros(0), preds[0, 0]
        return np.asarray(boxes, dtype=np.float32), np.asarray(scores, dtype=np.float32), preds[0, 0]

    def _zoomed(self, rgb: np.ndarray, quads: np.ndarray, prob: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        """Boxes found by detecting again, enlarged, inside text-like areas the first pass left without a box."""
        p = self.params
        found_q, found_s = [np.zeros((0, 4, 2), np.float32)], [np.zeros(0, np.float32)]
        if prob is None:
            return found_q[0], found_s[0]
        H, W = rgb.shape[:2]
        prob = cv2.resize(prob, (W, H))
        covered = np.zeros((H, W), np.uint8)
        cv2.fillPoly(covered, [q.astype(np.int32) for q in quads], 1)
        mask = ((prob > p.zoom_prob) & (covered == 0)).astype(np.uint8)
        count, _, stats, _ = cv2.connectedComponentsWithStats(mask)
        areas = sorted((s for s in stats[1:count] if s[4] >= p.zoom_min_area_px), key=lambda s: -s[4])
        for x, y, w, h, _ in areas[: p.zoom_regions]:
            margin = int(0.25 * max(w, h)) + 6
            x0, y0, x1, y1 = max(0, x - margin), max(0, y - margin), min(W, x + w + margin), min(H, y + h + margin)
            scale = min(3.0, p.zoom_side_px / max(x1 - x0, y1 - y0))
            crop = cv2.resize(rgb[y0:y1, x0:x1], None, fx=scale, fy=scale, interpolation=cv2.INTER_CUBIC)
            q, sc, _ = self._detect(np.ascontiguousarray(crop))
            found_q.append((q / scale + np.array([x0, y0], np.float32)).astype(np.float32))
            found_s.append(sc.astype(np.float32))
        return np.concatenate(found_q), np.concatenate(found_s)

    def spot(self, rgb: np.ndarray) -> list[TextRegion]:
        quads, det_scores, prob = self._detect(rgb)
        if self.params.zoom_regions:
            more, more_scores = self._zoomed(rgb, quads, prob)
            quads = np.concatenate([quads.reshape(-1, 4, 2).astype(np.float32), more])
            det_scores = np.concatenate([det_scores.astype(np.float32), more_scores])
        if not len(quads):
            return []
        crops, keep = [], []
        for k, quad in enumerate(quads):
            crop = _rectify(rgb, quad)
            if crop is None or crop.shape[0] < self.params.min_height_px:
                continue
            crops.append(crop)
            keep.append(k)
        if not crops:
            return []
        order = np.argsort([-c.shape[0] * c.shape[1] for c in crops])[: self.params.max_regions]
        crops = [crops[i] for i in order]
        keep = [keep[i] for i in order]
        texts, scores, feats, probs = self.recognize(crops)
        regions = [
            TextRegion(quads[k], t, s, float(det_scores[k]), f, p, crop)
            for k, t, s, f, p, crop in zip(keep, texts, scores, feats, probs, crops)
        ]
        return self._read_arcs(rgb, regions, prob) if self.params.arc_regions else regions

    def _read_arcs(self, rgb: np.ndarray, regions: list[TextRegion], prob: np.ndarray | None) -> list[TextRegion]:
        """Curved boxes and chains of fragments read again straightened (``arc_regions``; curved.py).

        A box is tried when its text kernel (the detector's probability map inside it) bends like an arc; a
        chain when its fragments turn, or, straight, read as one line. A box keeps its reading unless the arc
        reads at least one more confident character; a chain becomes one region when its reading has at least
        0.8 of its fragments' confident characters together (fragments overlap: their sum counts some twice)."""
        p = self.params
        quads = np.stack([r.quad for r in regions]).astype(np.float32)
        chains = [c for c in chain_fragments(quads, p.arc_join_gap) if len(c) > 1] if p.arc_join_gap > 0 else []
        tries = [(upright_quad(quads[c].reshape(-1, 2)), c, chain_bend(quads[c])) for c in chains]
        chained = {i for c in chains for i in c}
        kernel = None
        for i, r in enumerate(regions):
            h, w = r.crop.shape[:2]
            if i in chained or r.score >= p.arc_max_score or h < p.arc_min_height_px or w > p.arc_max_aspect * h:
                continue
            if kernel is None and prob is not None:
                kernel = (cv2.resize(prob, (rgb.shape[1], rgb.shape[0])) > p.det_thresh).astype(np.uint8)
            bend = kernel_bend(_rectify(kernel, r.quad)) if kernel is not None else 0
            if bend != 0:
                tries.append((r.quad, [i], bend))
        tries.sort(key=lambda t: -cv2.contourArea(t[0].astype(np.float32)))
        replaced: dict[int, TextRegion | None] = {}
        for quad, members, bend in tries[: p.arc_regions]:
            whole = len(members) > 1
            crop = _rectify(rgb, quad) if whole else regions[members[0]].crop
            if crop is None or crop.shape[1] < crop.shape[0]:
                continue
            text, score, feature, char_probs, best_crop = self._best_arc(crop, bend)
            before = sum(confident_chars(regions[i].text, regions[i].score) for i in members)
            if confident_chars(text, score) < (0.8 * before if whole else before + 1.0):
                continue
            det = max(regions[i].det_score for i in members)
            replaced[members[0]] = TextRegion(quad, text, score, det, feature, char_probs, best_crop)
            replaced.update({i: None for i in members[1:]})
        out = [replaced.get(i, r) for i, r in enumerate(regions)]
        return [r for r in out if r is not None]

    def _best_arc(self, crop: np.ndarray, bend: int):
        """The most confident reading of ``crop``: as it is when ``bend`` is 0, else straightened along the arcs
        of ARC_SAGITTAS bent that way (1: the ends low), then halfway to the neighbours of the best one."""
        if bend == 0:
            return tuple(x[0] for x in self.recognize([crop])) + (crop,)
        up = bend > 0
        crops = [arc_unwarp(crop, s, up) for s in ARC_SAGITTAS]
        readings = list(zip(*self.recognize(crops), crops))
        k = max(range(len(readings)), key=lambda n: confident_chars(*readings[n][:2]))
        finer = [(ARC_SAGITTAS[k] + ARC_SAGITTAS[j]) / 2 for j in (k - 1, k + 1) if 0 <= j < len(ARC_SAGITTAS)]
        more = [arc_unwarp(crop, s, up) for s in finer]
        readings += list(zip(*self.recognize(more), more))
        return max(readings, key=lambda r: confident_chars(*r[:2]))

    def recognize(self, crops: list[np.ndarray]):
        """Strings, confidences, features and character posteriors of rectified text crops."""
        texts, scores, feats, probs = [None] * len(crops), [0.0] * len(crops), [None] * len(crops), [None] * len(crops)
        order = np.argsort([c.shape[1] / c.shape[0] for c in crops])  # similar widths batch well
        for start in range(0, len(crops), self.params.rec_batch):
            idx = order[start : start + self.params.rec_batch]
            ratios = [crops[i].shape[1] / crops[i].shape[0] for i in idx]
            width = int(math.ceil(REC_HEIGHT * max(max(ratios), 320 / REC_HEIGHT) / 8) * 8)
            batch = np.zeros((len(idx), 3, REC_HEIGHT, width), np.float32)
            valid = []
            for b, i in enumerate(idx):
                w = min(width, int(math.ceil(REC_HEIGHT * ratios[b])))
                img = cv2.resize(_as_bgr(crops[i]), (max(w, 8), REC_HEIGHT)).astype(np.float32)
                batch[b, :, :, : img.shape[1]] = (img.transpose(2, 0, 1) / 255.0 - 0.5) / 0.5
                valid.append(img.shape[1])
            logits, seq = self._rec.run(None, {"x": batch})
            for b, i in enumerate(idx):
                steps = max(1, min(seq.shape[1], int(math.ceil(valid[b] / width * seq.shape[1]))))
                f = seq[b, :steps].mean(axis=0)
                feats[i] = (f / (np.linalg.norm(f) or 1.0)).astype(np.float32)
                p = logits[b, : max(1, int(math.ceil(valid[b] / width * logits.shape[1])))]
                texts[i], scores[i] = _ctc_decode(p, self._chars)
                bag = p[:, 1:].mean(axis=0)  # drop the blank: what characters, not where
                probs[i] = (bag / (np.linalg.norm(bag) or 1.0)).astype(np.float32)
        return texts, scores, feats, probs


def _as_bgr(rgb: np.ndarray) -> np.ndarray:
    if rgb is None or not isinstance(rgb, np.ndarray) or rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.size == 0:
        shape = None if not isinstance(rgb, np.ndarray) else rgb.shape
        raise InputError(f"spotter input must be an RGB image (H, W, 3), got {shape}")
    return np.ascontiguousarray(rgb[..., ::-1])


def _rectify(rgb: np.ndarray, quad: np.ndarray) -> np.ndarray | None:
    """The quadrilateral's content, warped upright; vertical text turned to horizontal."""
    q = quad.astype(np.float32)
    w = int(max(np.linalg.norm(q[0] - q[1]), np.linalg.norm(q[2] - q[3])))
    h = int(max(np.linalg.norm(q[0] - q[3]), np.linalg.norm(q[1] - q[2])))
    if w < 2 or h < 2:
        return None
    dst = np.array([[0, 0], [w, 0], [w, h], [0, h]], np.float32)
    crop = cv2.warpPerspective(rgb, cv2.getPerspectiveTransform(q, dst), (w, h), borderMode=cv2.BORDER_REPLICATE)
    if h >= 1.5 * w:  # vertical text (CJK signs): read it as PP-OCR does, rotated
        crop = np.rot90(crop)
    return np.ascontiguousarray(crop)


def _ctc_decode(logits: np.ndarray, chars: list[str]) -> tuple[str, float]:
    idx = logits.argmax(axis=1)
    conf = logits.max(axis=1)
    out, probs, prev = [], [], -1
    for k, c in zip(idx, conf):
        if k != prev and k != 0:
            out.append(chars[k] if k < len(chars) else "")
            probs.append(float(c))
        prev = k
    return "".join(out).strip(), float(np.mean(probs)) if probs else 0.0


@hookimpl
def sigframe_register_components(registry) -> None:
    registry.add(PPOCRSpotter)
