"""How often exploration sends the robot back to a frontier it was sent to before, from finished trials.

    python benchmarks/frontier_returns.py out/open-world/trials [--radius 3] [--after 30]

Reads each trial's goal log (trajectory.json, ``goals``: t, kind, x, y[, viewpoint id]). Consecutive frontier
goals within ``--radius`` m are one visit; a visit is a return when an earlier visit ended within ``--radius`` m
of it more than ``--after`` s before. A frontier that a pass does not clear (a wall carved away by grazing rays,
glass, a void) shows up as returns to it. Prints one line per trial and the total per method.
"""

from __future__ import annotations

import argparse
import json
import math
from collections import defaultdict
from pathlib import Path


def frontier_visits(goals: list, radius_m: float) -> list[tuple[float, float, tuple[float, float]]]:
    """(start t, end t, xy) of each visit: a run of frontier goals each within ``radius_m`` of the first."""
    visits: list[tuple[float, float, tuple[float, float]]] = []
    for t, kind, x, y, *_ in goals:
        if kind != "frontier":
            continue
        if visits and math.dist(visits[-1][2], (x, y)) < radius_m:
            visits[-1] = (visits[-1][0], t, visits[-1][2])
        else:
            visits.append((t, t, (x, y)))
    return visits


def returns(goals: list, radius_m: float = 3.0, after_s: float = 30.0) -> tuple[int, int]:
    """(visits, returns) of one trial's goal log."""
    visits = frontier_visits(goals, radius_m)
    back = sum(
        any(math.dist(xy, v[2]) < radius_m and t0 - v[1] > after_s for v in visits[:k])
        for k, (t0, _, xy) in enumerate(visits)
    )
    return len(visits), back


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trials", type=Path, help="a bench explore trials folder (method/venue/start/seed)")
    ap.add_argument("--radius", type=float, default=3.0, help="m: goals this close are the same spot")
    ap.add_argument("--after", type=float, default=30.0, help="s: a later visit counts as a return")
    args = ap.parse_args()
    files = sorted(args.trials.glob("*/*/*/*/trajectory.json"))
    if not files:
        raise SystemExit(f"{args.trials}: no */*/*/*/trajectory.json under it (a bench explore trials folder?)")
    total: dict[str, list[int]] = defaultdict(lambda: [0, 0, 0])
    for f in files:
        method, venue, start, seed = f.parts[-5:-1]
        n, back = returns(json.loads(f.read_text()).get("goals", []), args.radius, args.after)
        print(f"{method:32s} {venue:16s} {start} {seed}  visits {n:4d}  returns {back:3d}")
        acc = total[method]
        acc[0], acc[1], acc[2] = acc[0] + 1, acc[1] + n, acc[2] + back
    print()
    for method, (trials, n, back) in sorted(total.items()):
        print(f"{method:32s} {trials:3d} trials  visits {n:5d}  returns {back:4d} ({100 * back / max(n, 1):.1f}%)")


if __name__ == "__main__":
    main()
