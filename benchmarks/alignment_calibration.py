"""Does the venue map's alignment know how wrong it is? Its predicted places against the true signs.

    python benchmarks/alignment_calibration.py out/open-world/trials [out/open-world-dev/trials ...]
        [--inflate 0 0.1 0.2 0.3] [--by venue anchors] [--set aligner.params.KEY=VALUE ...]

For every finished trial under the folders (simulated: the truth comes from the
trial's world), the landmarks it recognised rightly are fitted in the order
they were found, as the agent's aligner (the trial's config) fitted them: after
each one from the second on, every landmark not found yet is predicted, and
its error (to the nearest sign showing its name) is set against the standard
deviation the alignment gives for it (``Similarity2D.position_std``). For a
calibrated 2-D Gaussian, error / std has a median of 1.18 and 86% of errors
lie within 2 std. ``--inflate a`` adds ``a`` x the distance from the
predicted place to the nearest fitted landmark to that std (in quadrature): a
venue map's distortion is smooth, so a place far from every anchor is off by
more than the anchors' residuals say.
A last table counts the fits that judged one of those landmarks (all of them
right recognitions) false.
"""

from __future__ import annotations

import argparse
import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from sigframe.alignment import venue_to_right_handed
from sigframe.config import load_config
from sigframe.registry import Kind


def predictions(trial: Path, overrides: tuple[str, ...] = ()) -> tuple[dict[str, list[tuple]], dict[str, list]]:
    """Every prediction the trial's alignment made, as (venue, error m, std m, distance to the nearest anchor m,
    anchors fitted, their world spread m), under "as run" (the trial's aligner) and, with ``overrides``, under
    "with --set" (the trial's config with them applied); and, for each fit, how many of its landmarks (every
    one a right recognition) it judged false."""
    cfg = load_config(trial / "config.resolved.yaml", ())
    env = cfg.components[Kind.ENVIRONMENT].build()
    try:
        venue, world, robot = env.venue_map(), env.ground_truth().truth(), env.robot_spec()
    finally:
        env.close()
    aligners = {"as run": cfg.components[Kind.ALIGNER].build(robot)}
    if overrides:
        aligners["with --set"] = (
            load_config(trial / "config.resolved.yaml", overrides).components[Kind.ALIGNER].build(robot)
        )
    recognitions = json.loads((trial / "trajectory.json").read_text(encoding="utf-8"))["recognitions"]
    right = [r for r in recognitions if r["correct"]]
    ids = [lm.id for lm in venue.landmarks]
    map_xy = dict(
        zip(ids, venue_to_right_handed(np.array([lm.position for lm in venue.landmarks], float), venue.frame))
    )
    signs = defaultdict(list)
    for s in world.landmark_signs:
        signs[s.text].append(s.centre[:2])
    out = {label: [] for label in aligners}
    judged_false = {label: [] for label in aligners}
    name = trial.parts[-3]
    every = np.array(list(map_xy.values()))
    for n in range(2, len(right) + 1):
        anchors = right[:n]
        world_xy = np.array([r["centroid"][:2] for r in anchors])
        anchor_map_xy = np.array([map_xy[r["landmark_id"]] for r in anchors])
        spread = float(np.ptp(world_xy, axis=0).max())
        found = {r["landmark_id"] for r in anchors}
        for label, aligner in aligners.items():
            T = aligner.fit(anchor_map_xy, world_xy, every, world_xy)
            if T is None or T.covariance is None:
                continue
            judged_false[label].append(len(T.outliers))
            for lm in venue.landmarks:
                if lm.id in found or lm.name not in signs:
                    continue
                p = T.place(map_xy[lm.id][None])[0]
                err = float(np.min(np.linalg.norm(np.array(signs[lm.name]) - p, axis=1)))
                std = float(T.position_std(map_xy[lm.id][None])[0])
                far = float(np.min(np.linalg.norm(world_xy - p, axis=1)))
                out[label].append((name, err, std, far, n, spread))
    return out, judged_false


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("trials", nargs="+", type=Path, help="folders of finished trials (a sweep's OUT/trials)")
    ap.add_argument("--inflate", type=float, nargs="+", default=[0.0, 0.1, 0.2, 0.3])
    ap.add_argument(
        "--by",
        choices=["venue", "anchors"],
        nargs="+",
        default=["venue"],
        help="group by venue and/or by how many landmarks were fitted (a table each)",
    )
    ap.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="also refit with the trial's config so overridden (e.g. aligner.params.distortion_per_m=0.3)",
    )
    a = ap.parse_args()
    rows, judged_false = defaultdict(list), defaultdict(list)
    for root in a.trials:
        for metrics in sorted(root.glob("**/metrics.json")):
            found, dropped = predictions(metrics.parent, tuple(a.overrides))
            for label in found:
                rows[label] += found[label]
                judged_false[label] += dropped[label]
    if not rows["as run"]:
        raise SystemExit(f"no finished trial with two right recognitions under {', '.join(map(str, a.trials))}")
    for by in a.by:
        _table(rows, by, a.inflate)
    print("\n| aligner | fits (right recognitions only) | fits that judged a true landmark false |\n|---|---|---|")
    for label, counts in judged_false.items():
        print(f"| {label} | {len(counts)} | {sum(c > 0 for c in counts)} |")


def _table(rows: dict[str, list[tuple]], by: str, inflate: list[float]) -> None:
    print(
        f"\n| aligner | {by} | predictions | median error (m) | median std (m) | median anchor spread (m) | inflate | "
        "median error / std | within 2 std |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for label, found in rows.items():
        groups = defaultdict(list)
        for venue, *rest in found:
            groups[venue if by == "venue" else _anchor_group(rest[3])].append(rest)
        for group, vals in sorted(groups.items()) + [("all", [r[1:] for r in found])]:
            err, std, far, _, spread = (np.array(v) for v in zip(*vals))
            for k in inflate:
                z = err / np.sqrt(std**2 + (k * far) ** 2)
                print(
                    f"| {label} | {group} | {len(err)} | {np.median(err):.1f} | {np.median(std):.1f} | "
                    f"{np.median(spread):.1f} | {k:g} | {np.median(z):.2f} | {np.mean(z <= 2):.0%} |"
                )


def _anchor_group(n: int) -> str:
    return {2: "2", 3: "3"}.get(n, "4-5" if n <= 5 else "6+")


if __name__ == "__main__":
    main()
