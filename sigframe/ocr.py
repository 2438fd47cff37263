"""PP-OCRv6 through the ``rapidocr`` wheel (models ship inside it; no download).

Used to read landmark names off venue-map images (paper IV-A used CnOCR for
this step). The online text spotter with latent features is a ``spotter``
plugin of its own.
"""

from __future__ import annotations

import functools
import logging
from dataclasses import dataclass

import numpy as np

from .types import quad_box

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class OcrText:
    """One text line read from an image: its quadrilateral, string and confidence."""

    quad: np.ndarray  # (4, 2) float, image pixels, clockwise from top-left
    text: str
    score: float

    @property
    def box(self) -> tuple[float, float, float, float]:
        return quad_box(self.quad)

    @property
    def centre(self) -> tuple[float, float]:
        c = self.quad.mean(axis=0)
        return float(c[0]), float(c[1])

    @property
    def height(self) -> float:
        # the shorter side of the quadrilateral: robust to rotated labels
        q = self.quad
        sides = np.linalg.norm(q - np.roll(q, -1, axis=0), axis=1)
        return float(min(sides[0] + sides[2], sides[1] + sides[3]) / 2.0)


@functools.lru_cache(maxsize=4)
def rapidocr_engine(det_limit_side_len: int = 2000, det_limit_type: str = "max", text_score: float = 0.5):
    """A cached RapidOCR engine (PP-OCRv6 det + rec, onnxruntime on the CPU)."""
    from rapidocr import RapidOCR

    return RapidOCR(
        params={
            "Global.log_level": "error",
            "Global.text_score": text_score,
            "Det.limit_side_len": det_limit_side_len,
            "Det.limit_type": det_limit_type,
        }
    )


def read_text(image_bgr: np.ndarray, engine=None) -> list[OcrText]:
    """Every text line PP-OCR finds in a BGR image."""
    engine = engine or rapidocr_engine()
    result = engine(image_bgr)
    if result.boxes is None or result.txts is None:
        return []
    return [
        OcrText(np.asarray(box, dtype=float), str(txt), float(score))
        for box, txt, score in zip(result.boxes, result.txts, result.scores)
    ]
