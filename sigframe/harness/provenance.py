"""Where an episode ran: the code, the numerical libraries and the CPU, written beside its outputs.

An episode is repeatable by seed only on the same software and CPU: onnxruntime,
OpenCV and MuJoCo's renderer pick kernels by the CPU's vector extensions and
change numerics between releases, and a one-pixel change in a rendered sign can
turn a trial. ``provenance.json`` says what a trial's numbers were measured
on, so that two trials are compared only where it matches.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

# the distributions whose numerics reach an episode's result (rendering, OCR, geometry, planning)
NUMERICAL_PACKAGES = (
    "numpy",
    "scipy",
    "opencv-python-headless",
    "onnxruntime",
    "rapidocr",
    "mujoco",
    "torch",
    "shapely",
    "networkx",
    "ompl",
    "scikit-image",
    "pillow",
    "filterpy",
    "rapidfuzz",
)
# the CPU features that change which kernels the numerical libraries run
VECTOR_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512_vnni", "amx_tile", "asimd", "sve")


def provenance(cpuinfo: Path = Path("/proc/cpuinfo")) -> dict[str, Any]:
    """The code (sigframe's version and git commit), Python, the numerical packages' versions and the CPU."""
    from .. import __version__

    return {
        "sigframe": __version__,
        "git_commit": _git_commit(Path(__file__).resolve().parents[2]),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu": _cpu(cpuinfo),
        "packages": {name: _version(name) for name in NUMERICAL_PACKAGES},
    }


def _version(distribution: str) -> str | None:
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return None


def _git_commit(tree: Path) -> str | None:
    """HEAD of the checkout sigframe runs from, '+dirty' when it has uncommitted changes; None when it is
    not run from a checkout (an installed wheel, even one inside another project's tree)."""
    if not (tree / ".git").exists():
        return None
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=tree, capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=tree,
            capture_output=True,
            text=True,
            timeout=10,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def _cpu(cpuinfo: Path) -> dict[str, Any]:
    """Model, logical cores and vector extensions; from /proc/cpuinfo where there is one (Linux)."""
    model, flags = platform.processor() or None, set()
    if cpuinfo.is_file():
        for line in cpuinfo.read_text(encoding="utf-8", errors="replace").splitlines():
            key, _, value = line.partition(":")
            key = key.strip()
            if key in ("model name", "Model") and model in (None, "", platform.machine()):
                model = value.strip()
            elif key in ("flags", "Features") and not flags:
                flags = set(value.split())
    return {
        "model": model,
        "machine": platform.machine(),
        "logical_cores": os.cpu_count(),
        "vector_flags": [f for f in VECTOR_FLAGS if f in flags],
    }
