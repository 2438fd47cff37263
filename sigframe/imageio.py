"""Reading images with errors that name the file and the problem."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from .errors import InputError


def read_image_bgr(path: str | Path, what: str = "image") -> np.ndarray:
    """An 8-bit BGR image from ``path``; InputError if it is missing, empty or not an image."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such {what} file")
    if path.is_dir():
        raise InputError(f"{path}: is a directory, expected an {what} file")
    raw = np.fromfile(str(path), dtype=np.uint8)  # imdecode handles non-ASCII paths
    if raw.size == 0:
        raise InputError(f"{path}: {what} file is empty (0 bytes)")
    image = cv2.imdecode(raw, cv2.IMREAD_COLOR)
    if image is None or image.size == 0:
        raise InputError(f"{path}: cannot decode {what} (corrupt or not an image format OpenCV reads)")
    return image
