"""Fitting a frame's walls to its depth (rectify.wall_planes): the one-pass RANSAC against scikit-image's.

    python benchmarks/speed_wall_planes.py [--config examples/open-world/scene2-mall.yaml] [--signs 6] [--repeats 3]

Frames of the config's simulated venue (pedestrians off), viewing each of its
first ``--signs`` landmark signs from 3, 6 and 10 m, head-on and 60 degrees
to either side (views whose pose is blocked are skipped), get their walls
fitted by ``wall_planes`` with the wall views of ``run.wall_views`` (or the
defaults). Each RANSAC is timed in turn, ``--repeats`` times over all
frames, and the planes each finds are compared: they must be the same.
Medians on this machine: compare within one run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
import warnings
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def frames(env, signs: int, distances=(3.0, 6.0, 10.0), angles=(-60.0, 0.0, 60.0)):
    from sigframe.errors import InputError

    env.reset(0)
    out = []
    for sign in env.truth().landmark_signs[:signs]:
        for d in distances:
            for a in angles:
                try:
                    out.append(env.set_pose(sign.viewing_pose(d, a)))
                except InputError:  # inside a wall or a shop
                    continue
    return out


def scikit_image_ransac(xy, threshold, max_trials, rng):
    """What wall_planes called before the one-pass RANSAC."""
    from skimage.measure import LineModelND, ransac

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model, inliers = ransac(
            xy, LineModelND, min_samples=2, residual_threshold=threshold, max_trials=max_trials, rng=rng
        )
    return None if model is None else inliers


def same_planes(a: list, b: list) -> bool:
    """Two frames' wall lists hold the same planes, field for field."""
    import dataclasses

    import numpy as np

    return len(a) == len(b) and all(
        all(np.array_equal(x, y) for x, y in zip(dataclasses.astuple(p), dataclasses.astuple(q))) for p, q in zip(a, b)
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(REPO / "examples" / "open-world" / "scene2-mall.yaml"))
    ap.add_argument("--signs", type=int, default=6, help="landmark signs viewed")
    ap.add_argument("--repeats", type=int, default=3, help="passes over all frames for each RANSAC")
    args = ap.parse_args()

    from sigframe import rectify
    from sigframe.config import load_config
    from sigframe.registry import Kind

    cfg = load_config(args.config, ["environment.params.world.pedestrians=0"])
    env = cfg.components[Kind.ENVIRONMENT].build()
    try:
        views = frames(env, args.signs)
    finally:
        env.close()
    params = cfg.run.wall_views or rectify.WallViewParams()
    one_pass = rectify.ransac_line
    timings: dict[str, list[float]] = {"scikit-image": [], "one-pass": []}
    planes: dict[str, list] = {}
    try:
        for _ in range(args.repeats):
            for name, fit in (("scikit-image", scikit_image_ransac), ("one-pass", one_pass)):
                rectify.ransac_line = fit
                found = []
                for obs in views:
                    t0 = time.perf_counter()
                    found.append(rectify.wall_planes(obs, params))
                    timings[name].append(1000 * (time.perf_counter() - t0))
                planes.setdefault(name, found)
    finally:
        rectify.ransac_line = one_pass
    median = {name: round(statistics.median(ms), 1) for name, ms in timings.items()}
    out = {
        "config": args.config,
        "frames": len(views),
        "walls_found": sum(map(len, planes["one-pass"])),
        "wall_planes_ms_median": median,
        "speedup": round(median["scikit-image"] / median["one-pass"], 2),
        "same_planes": all(map(same_planes, planes["scikit-image"], planes["one-pass"])),
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
