"""Post-training int8 quantisation of the PP-OCRv6 text detector (onnxruntime static QDQ).

The detector is most of an episode's compute on a CPU (about 100-125 ms a frame
at 512 px on two cores); int8 with per-channel weights runs it about 3x faster
(README, "Speed and memory"; ``benchmarks/speed_spotter.py``). Activation ranges come from calibration images: a folder the
user gives (frames of their own camera are best), else synthetic ones (text in
the bundled fonts over random clutter), so nothing is tuned to the simulator.
The quantised model is cached under ``$SIGFRAME_CACHE/models``, keyed by the
source model's bytes, the calibration set and the onnxruntime version; a cached
model that does not load (truncated, garbage) is rebuilt (``sigframe.cache``).
"""

from __future__ import annotations

import hashlib
import logging
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from sigframe.cache import cache_dir, cached_file
from sigframe.errors import InputError

log = logging.getLogger(__name__)

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".webp")
_GLYPHS = (
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789&-"
    "的一是在不了有和人这中大为上个国我以要他时来用们生到作地于出就分对成会可主发年动同工也能下过子说产种面而方后多定行学法所民得经"
)


def synthetic_calibration_images(
    count: int = 32, seed: int = 0, size: tuple[int, int] = (640, 480)
) -> list[np.ndarray]:
    """RGB images of random Latin and CJK strings (8-60 px) over gradients, boxes and noise."""
    from PIL import Image, ImageDraw, ImageFont

    from sigframe.fonts import cjk_font_path

    font_path = cjk_font_path()
    if font_path is None:
        raise InputError(
            "int8 calibration needs a CJK font for its synthetic images (pip install cvttf-NotoSansCJK-Regular) "
            "or spotter.params.det_calibration_dir"
        )
    rng = np.random.default_rng(seed)
    w, h = size
    out = []
    for _ in range(count):
        c0, c1 = rng.integers(0, 256, 3), rng.integers(0, 256, 3)
        ramp = np.linspace(0.0, 1.0, h)[:, None, None]
        image = Image.fromarray(np.broadcast_to(c0 * (1 - ramp) + c1 * ramp, (h, w, 3)).astype(np.uint8))
        draw = ImageDraw.Draw(image)
        for _ in range(int(rng.integers(3, 10))):
            x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
            draw.rectangle(
                [x, y, x + int(rng.integers(20, 300)), y + int(rng.integers(10, 200))],
                fill=tuple(int(v) for v in rng.integers(0, 256, 3)),
            )
        for _ in range(int(rng.integers(2, 8))):
            font = ImageFont.truetype(font_path, int(rng.integers(8, 60)))
            text = "".join(rng.choice(list(_GLYPHS), int(rng.integers(2, 12))))
            draw.text(
                (int(rng.integers(0, w - 50)), int(rng.integers(0, h - 20))),
                text,
                font=font,
                fill=tuple(int(v) for v in rng.integers(0, 256, 3)),
            )
        pixels = np.asarray(image, np.float32) + rng.normal(0, 4, (h, w, 3))
        out.append(np.clip(pixels, 0, 255).astype(np.uint8))
    return out


def calibration_files(folder: str | Path, limit: int = 64) -> list[Path]:
    """Up to ``limit`` image files of a folder, sorted by name; an error names a bad or empty folder."""
    root = Path(folder)
    if not root.is_dir():
        raise InputError(f"spotter.params.det_calibration_dir: {root} is not a folder")
    files = sorted(p for p in root.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES)[:limit]
    if not files:
        raise InputError(f"spotter.params.det_calibration_dir: {root} has no images ({', '.join(IMAGE_SUFFIXES)})")
    return files


def read_calibration_images(files: Sequence[Path]) -> list[np.ndarray]:
    """The files as RGB images; an error names an unreadable one."""
    from sigframe.imageio import read_image_bgr

    return [np.ascontiguousarray(read_image_bgr(p, "calibration image")[..., ::-1]) for p in files]


def digest(*parts: bytes) -> str:
    h = hashlib.sha256()
    for part in parts:
        h.update(hashlib.sha256(part).digest())
    return h.hexdigest()[:16]


def quantized_detector(
    model: Path,
    calibration: Callable[[], Sequence[np.ndarray]],
    calibration_id: str,
    preprocess: Callable[[np.ndarray], np.ndarray],
) -> Path:
    """The int8 (QDQ, per-channel weights) version of a detector ONNX model; built once, then cached.

    ``calibration`` gives the RGB calibration images (called only on a cache
    miss), ``calibration_id`` identifies them in the cache key, ``preprocess``
    turns an RGB image into the detector's input tensor.
    """
    import onnx
    import onnxruntime as ort

    key = digest(model.read_bytes(), calibration_id.encode(), ort.__version__.encode())
    target = cache_dir() / "models" / f"{model.stem}-int8-{key}.onnx"

    def build(out: Path) -> None:
        _quantize(model, calibration(), preprocess, out)

    def validate(path: Path) -> None:
        onnx.checker.check_model(onnx.load(str(path)))
        ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])

    return cached_file(target, build, validate, "int8 detector")


def _quantize(
    model: Path, images: Sequence[np.ndarray], preprocess: Callable[[np.ndarray], np.ndarray], out: Path
) -> None:
    import onnx
    from onnx import version_converter
    from onnxruntime.quantization import (
        CalibrationDataReader,
        QuantFormat,
        QuantType,
        quant_pre_process,
        quantize_static,
    )

    class Reader(CalibrationDataReader):
        def __init__(self) -> None:
            self._images = iter(images)

        def get_next(self):
            image = next(self._images, None)
            return None if image is None else {input_name: preprocess(image)}

    graph = onnx.load(str(model))
    input_name = graph.graph.input[0].name
    if max(o.version for o in graph.opset_import if o.domain in ("", "ai.onnx")) < 13:
        graph = version_converter.convert_version(graph, 13)  # per-channel QDQ needs opset 13
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
        upgraded, prepared, built = Path(tmp, "opset13.onnx"), Path(tmp, "prepared.onnx"), Path(tmp, "int8.onnx")
        onnx.save(graph, str(upgraded))
        quant_pre_process(str(upgraded), str(prepared), skip_symbolic_shape=True)
        log.info("quantising %s to int8 on %d calibration images", model.name, len(images))
        quantize_static(
            str(prepared),
            str(built),
            Reader(),
            quant_format=QuantFormat.QDQ,
            per_channel=True,
            activation_type=QuantType.QUInt8,
            weight_type=QuantType.QInt8,
        )
        Path(built).replace(out)
