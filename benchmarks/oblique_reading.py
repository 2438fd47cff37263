"""How askew can a sign be and still be read? The camera's image against facade-rectified views.

    python benchmarks/oblique_reading.py [--venue scene2] [--angles 0 45 55 65 75] [--distances 3 5]
        [--out out/oblique]

In the simulated mall (the venue's landmark shops, no pedestrians), every
landmark sign is looked at from ``distance`` m, ``angle`` deg off its normal to
either side, with the camera turned part of the way along the wall as a robot
driving past it would be (0.4 x angle, at most 25 deg, so the sign stays in its
70 deg view). A view counts as read when the spotter's reading of some region
is the sign's text exactly: once with the camera's image alone
(``PPOCRSpotter.spot``), once with the walls seen askew rectified from depth as
well (``sigframe.rectify.spot_with_wall_views``, ``run.wall_views`` at its
defaults). Exact text is stricter than the recognizers, which match features
against prior images, but it says what the spotter saw. Poses that are not free
for the robot are skipped. Writes ``oblique.json`` and ``oblique.md``; the time
per view is the median, both ways, on this machine.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

from sigframe.errors import InputError
from sigframe.rectify import WallViewParams, spot_with_wall_views
from sigframe.registry import default_registry


def measure(venue: str, angles: list[float], distances: list[float]) -> list[dict]:
    reg = default_registry()
    env = reg.build("environment", "sim-mall", world={"source": venue, "layout": "landmarks-only", "pedestrians": 0})
    env.reset(0)
    spotter = reg.build("spotter", "ppocr")
    params = WallViewParams()
    signs = [s for s in env.truth().landmark_signs if s.id.startswith("sign_")]  # wall signs, not blades
    rows = []
    for angle in angles:
        for distance in distances:
            row = {"angle_deg": angle, "distance_m": distance, "views": 0, "camera": 0, "walls": 0}
            camera_s, walls_s = [], []
            for sign in signs:
                for side in (1, -1):
                    turn = -side * math.radians(min(25.0, 0.4 * angle))
                    try:
                        obs = env.set_pose(sign.viewing_pose(distance, side * angle, yaw_offset=turn))
                    except InputError:
                        continue
                    t0 = time.perf_counter()
                    camera = {r.text for r in spotter.spot(obs.rgb)}
                    t1 = time.perf_counter()
                    walls = {r.text for r in spot_with_wall_views(spotter, obs, params)}
                    walls_s.append(time.perf_counter() - t1)
                    camera_s.append(t1 - t0)
                    row["views"] += 1
                    row["camera"] += sign.text in camera
                    row["walls"] += sign.text in walls
            row["camera_ms"] = round(1000 * statistics.median(camera_s), 1) if camera_s else None
            row["walls_ms"] = round(1000 * statistics.median(walls_s), 1) if walls_s else None
            rows.append(row)
            print(row, flush=True)
    env.close()
    return rows


def table(rows: list[dict], venue: str) -> str:
    lines = [
        f"Signs read exactly ({venue}, simulated; every landmark wall sign from both sides): the camera's image "
        "alone against it plus rectified views of the walls seen askew",
        "",
        "| angle off the normal (deg) | distance (m) | views | camera image | + wall views | ms / view (camera, + walls) |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        n = max(r["views"], 1)
        lines.append(
            f"| {r['angle_deg']:g} | {r['distance_m']:g} | {r['views']} | {r['camera']} ({100 * r['camera'] / n:.0f}%)"
            f" | {r['walls']} ({100 * r['walls'] / n:.0f}%) | {r['camera_ms']}, {r['walls_ms']} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--venue", default="scene2", help="a sim-mall world source (scene1, scene2, caserne, ...)")
    ap.add_argument("--angles", type=float, nargs="+", default=[0, 45, 55, 65, 75])
    ap.add_argument("--distances", type=float, nargs="+", default=[3.0, 5.0])
    ap.add_argument("--out", type=Path, default=Path("out/oblique"))
    args = ap.parse_args()
    rows = measure(args.venue, args.angles, args.distances)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "oblique.json").write_text(json.dumps({"venue": args.venue, "rows": rows}, indent=1), encoding="utf-8")
    (args.out / "oblique.md").write_text(table(rows, args.venue), encoding="utf-8")
    print(table(rows, args.venue))


if __name__ == "__main__":
    main()
