"""Simulator benchmark: frame time, world build time, determinism.

    python benchmarks/speed_simulator.py [--frames 60] [--json out.json]

Reports medians over repeated runs on this machine (a shared, noisy one:
compare ratios measured in one run, not absolute numbers across runs).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import time
from pathlib import Path

import numpy as np

from sigframe import default_registry
from sigframe.types import VelocityCommand

REPO = Path(__file__).resolve().parents[1]


def env_of(**world):
    cls = default_registry().get("environment", "sim-mall").cls
    vm = {"source": "paper"} if world.get("source") in ("scene1", "scene2") else {"source": "generated"}
    return cls(cls.Params(world=world, venue_map=vm))


def bench_frames(env, frames: int) -> dict:
    env.reset(0)
    world = env.world
    render, lidar, step = [], [], []
    for k in range(frames):
        t0 = time.perf_counter()
        world.render()
        t1 = time.perf_counter()
        world.lidar_scan(env.true_pose())
        t2 = time.perf_counter()
        env.step(VelocityCommand(0.6, 0.4 * math.sin(k / 5)), 0.1)  # a full observation, noise included
        t3 = time.perf_counter()
        render.append(t1 - t0)
        lidar.append(t2 - t1)
        step.append(t3 - t2)
    return {
        "rgb_depth_ms_median": 1000 * statistics.median(render),
        "lidar_ms_median": 1000 * statistics.median(lidar),
        "lidar_rays": len(world._lidar_dirs),
        "observation_ms_median": 1000 * statistics.median(step),
        "geoms": int(world.model.ngeom),
    }


WORLDS = {
    "scene2-landmarks-only": {"source": "scene2", "layout": "landmarks-only"},
    "scene2-mall": {"source": "scene2"},
    "caserne": {"source": "osm", "osm_path": str(REPO / "examples/venues/caserne.geojson"), "osm_level": "0"},
    "grand-place": {"source": "osm", "osm_path": str(REPO / "examples/venues/grand-place.geojson"), "osm_level": "1"},
}


def bench_build(name: str, repeats: int = 3) -> dict:
    """World build and first observation, median of ``repeats``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        env = env_of(**WORLDS[name])
        env.reset(0)
        times.append(time.perf_counter() - t0)
        shops = len(env.truth().shops)
        env.close()
    return {"build_s_median": round(statistics.median(times), 2), "shops": shops}


def check_determinism() -> bool:
    a, b = env_of(source="scene2", seed=5), env_of(source="scene2", seed=5)
    try:
        oa, ob = a.reset(3), b.reset(3)
        for _ in range(5):
            oa, ob = a.step(VelocityCommand(0.5, 0.2), 0.2), b.step(VelocityCommand(0.5, 0.2), 0.2)
        return bool(
            np.array_equal(oa.rgb, ob.rgb)
            and np.array_equal(oa.depth, ob.depth, equal_nan=True)
            and np.array_equal(oa.lidar_points, ob.lidar_points)
        )
    finally:
        a.close()
        b.close()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    results = {}
    for name, world in WORLDS.items():
        env = env_of(**world)
        try:
            results[name] = bench_frames(env, args.frames)
        finally:
            env.close()
        results[name].update(bench_build(name))
    results["deterministic"] = check_determinism()
    print(json.dumps(results, indent=2))
    if args.json:
        args.json.write_text(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
