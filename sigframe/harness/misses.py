"""Why an episode missed the landmarks it missed: never in view, seen only far or askew, or seen well.

Scoring only (reads the world's truth and the robot's true trajectory). A
landmark's sign is *in view* from a true pose when it lies within the
camera's fields of view (a sign overhead is out of the frame), in front of the sign (it is read from the
side its normal points to), within ``VIEW_RANGE_M`` and with a clear line of
sight over the true floor plan (shops, holes and walls block it; pedestrians
are not counted). A miss with a view within ``READ_RANGE_M`` and within
``FRONTAL_DEG`` of the sign's normal is a recognition miss (``seen_well``);
one seen only farther or more askew is ``far_or_askew``; one never in view is
an exploration miss.
"""

from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..truth import SignTruth, WorldTruth
from .oracle import free_space

VIEW_RANGE_M = 15.0
READ_RANGE_M = 8.0
FRONTAL_DEG = 45.0
KINDS = ("never_in_view", "far_or_askew", "seen_well")


@dataclass(frozen=True)
class Miss:
    """One landmark on the venue map, in the world, that the episode did not recognise."""

    name: str
    kind: str  # one of KINDS
    # the best view: the most head-on one within reading range, else the nearest; None when never in view
    best_view_m: float | None
    best_view_angle_deg: float | None  # its angle off the sign's normal
    views: int  # poses (one a step) from which a sign of it was in view


class LineOfSight:
    """Clear sight lines over a world's true floor plan (a 0.2 m raster of its free space)."""

    def __init__(self, truth: WorldTruth, resolution: float = 0.2) -> None:
        self.free, self.origin = free_space(truth, resolution, 0.0)
        self.resolution = resolution

    def clear(self, a, b, skip_end_m: float = 0.6) -> bool:
        """No blocked cell on the segment a -> b, but for its last ``skip_end_m`` (the sign's own facade)."""
        a, b = np.asarray(a[:2], float), np.asarray(b[:2], float)
        length = float(np.linalg.norm(b - a))
        n = max(2, int(length / (self.resolution / 2)))
        keep = np.linspace(0.0, 1.0, n) <= max(0.0, 1.0 - skip_end_m / max(length, 1e-9))
        pts = a + np.outer(np.linspace(0.0, 1.0, n)[keep], b - a)
        cells = np.floor((pts - self.origin) / self.resolution).astype(int)
        rows, cols = cells[:, 1], cells[:, 0]
        inside = (rows >= 0) & (rows < self.free.shape[0]) & (cols >= 0) & (cols < self.free.shape[1])
        return bool(inside.all() and self.free[rows, cols].all())


@dataclass(frozen=True)
class CameraModel:
    """What decides whether a sign is in the camera's view: its fields of view, yaw on the base, height."""

    hfov_deg: float
    vfov_deg: float
    yaw: float = 0.0  # of the optical axis from the base's heading
    height_m: float = 1.2
    pitch_deg: float = 0.0  # of the optical axis above the horizontal (the simulated robot's camera: 12)


def sign_views(
    sign: SignTruth, poses: np.ndarray, camera: CameraModel, sight: LineOfSight
) -> list[tuple[float, float]]:
    """(distance, angle off the sign's normal in degrees) of every pose (t, x, y, yaw) the sign is in view from."""
    centre, normal = np.asarray(sign.centre[:2], float), np.asarray(sign.normal, float)
    rise = float(sign.centre[2]) - camera.height_m
    out = []
    for _, x, y, yaw in poses:
        v = np.array([x, y]) - centre
        d = float(np.linalg.norm(v))
        if d < 1e-6 or d > VIEW_RANGE_M or float(v @ normal) <= 0:
            continue
        if abs(math.degrees(math.atan2(rise, d)) - camera.pitch_deg) > camera.vfov_deg / 2:  # above or below the frame
            continue
        bearing = math.atan2(-v[1], -v[0])  # from the camera to the sign
        off_axis = (bearing - yaw - camera.yaw + math.pi) % (2 * math.pi) - math.pi
        if abs(off_axis) > math.radians(camera.hfov_deg) / 2 or not sight.clear((x, y), centre):
            continue
        out.append((d, math.degrees(math.acos(min(1.0, float(v @ normal) / d)))))
    return out


def missed_landmarks(
    truth: WorldTruth,
    names: set[str],
    recognised: set[str],
    poses: np.ndarray,
    camera: CameraModel,
) -> list[Miss]:
    """A Miss for every landmark of ``names`` with a sign in the world that is not in ``recognised``."""
    sight = LineOfSight(truth)
    signs: dict[str, list[SignTruth]] = {}
    for s in truth.landmark_signs:
        if s.text in names and s.text not in recognised:
            signs.setdefault(s.text, []).append(s)
    misses = []
    for name in sorted(signs):
        views = [v for s in signs[name] for v in sign_views(s, poses, camera, sight)]
        if not views:
            misses.append(Miss(name, "never_in_view", None, None, 0))
            continue
        close = [v for v in views if v[0] <= READ_RANGE_M]
        d, angle = min(close, key=lambda v: v[1]) if close else min(views)
        well = d <= READ_RANGE_M and angle <= FRONTAL_DEG
        misses.append(Miss(name, "seen_well" if well else "far_or_askew", round(d, 2), round(angle, 1), len(views)))
    return misses


def trial_misses(folder: Path) -> list[Miss]:
    """The misses of a finished trial folder (its resolved config, metrics and trajectory): the world is built
    again from the config to read its truth."""
    from ..config import load_config
    from .explore import world_of

    folder = Path(folder)
    for needed in ("config.resolved.yaml", "metrics.json", "trajectory.json"):
        if not (folder / needed).exists():
            raise InputError(f"{folder}: no {needed}: not a finished episode folder")
    cfg = load_config(folder / "config.resolved.yaml", [])
    metrics = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    trajectory = json.loads((folder / "trajectory.json").read_text(encoding="utf-8"))
    poses = np.asarray(trajectory.get("true_trajectory") or [], float).reshape(-1, 4)
    world = world_of(cfg, "the missed-landmark analysis")
    truth, robot, names = world.truth, world.robot, set(world.names)
    recognised = set(metrics.get("recognized") or [])
    T = robot.base_T_camera
    axis = T[:3, 2]  # the optical axis in the base frame
    camera = CameraModel(
        robot.intrinsics.hfov_deg,
        robot.intrinsics.vfov_deg,
        math.atan2(axis[1], axis[0]),
        float(T[2, 3]),
        math.degrees(math.atan2(axis[2], math.hypot(axis[0], axis[1]))),
    )
    return missed_landmarks(truth, names, recognised, poses, camera)


def misses_report(trials_root: Path, out: Path) -> dict[str, Any]:
    """misses.json and misses.md for every finished trial under ``trials_root`` (OUT/trials/<method>/...)."""
    trials_root = Path(trials_root)
    folders = sorted(p.parent for p in trials_root.glob("*/*/*/*/metrics.json"))
    if not folders:
        raise InputError(f"{trials_root}: no finished trial (expected <method>/<venue>/start<k>/seed<s>/metrics.json)")
    rows = []
    for folder in folders:
        method, venue, start, seed = folder.relative_to(trials_root).parts
        for miss in trial_misses(folder):
            rows.append({"method": method, "venue": venue, "start": start, "seed": seed, **asdict(miss)})
    out.mkdir(parents=True, exist_ok=True)
    (out / "misses.json").write_text(json.dumps(rows, ensure_ascii=False, indent=1), encoding="utf-8")
    counts = Counter((r["method"], r["kind"]) for r in rows)
    trials = Counter(folder.relative_to(trials_root).parts[0] for folder in folders)
    lines = [
        "Landmarks missed, by why (simulated; true trajectory against the true floor plan): never in the "
        f"camera's view, in view only beyond {READ_RANGE_M:.0f} m or over {FRONTAL_DEG:.0f} deg off the sign's "
        f"normal, or seen within both (a recognition miss)",
        "",
        "| method | trials | missed | never in view | far or askew | seen well |",
        "|---|---|---|---|---|---|",
    ]
    for method in sorted(trials):
        missed = sum(counts[(method, k)] for k in KINDS)
        lines.append(
            f"| {method} | {trials[method]} | {missed} | " + " | ".join(str(counts[(method, k)]) for k in KINDS) + " |"
        )
    (out / "misses.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return {"trials": sum(trials.values()), "misses": len(rows)}
