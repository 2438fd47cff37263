"""Exploration benchmarks: replanning cycle time on a 100 m x 100 m map, memory over a long episode.

    python benchmarks/speed_replanning_memory.py [--cycles 30] [--memory-episode-s 900] [--memory-config CFG]

The memory episode runs scene2 by default (9 landmarks: it rarely ends before
the time limit, so the process is sampled over the whole episode).

Medians on this machine (shared and noisy: compare within one run).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import cv2
import numpy as np

from sigframe import default_registry
from sigframe.mapping import OccupancyGrid
from sigframe.types import Pose2D

REPO = Path(__file__).resolve().parents[1]


def half_known_mall(seed: int = 0) -> tuple[OccupancyGrid, Pose2D]:
    """A procedural mall cropped to 100 m x 100 m, its west half mapped (free/occupied), the rest unknown."""
    from sigframe_plugins.environments.sim_mall.floorplan import procedural_floorplan

    plan = procedural_floorplan(seed, n_shops=40, grid_spacing_m=24.0)
    x0, y0, _, _ = plan.bounds
    grid = OccupancyGrid.empty((x0 - 2, y0 - 2, x0 + 98, y0 + 98), 0.1)
    mask = np.zeros(grid.shape, np.uint8)
    ring = np.round((np.array(plan.walkable.exterior.coords) - grid.origin) / grid.resolution).astype(np.int32)
    cv2.fillPoly(mask, [ring], 1)
    for hole in plan.walkable.interiors:
        cv2.fillPoly(mask, [np.round((np.array(hole.coords) - grid.origin) / grid.resolution).astype(np.int32)], 0)
    walls = cv2.dilate(mask, np.ones((3, 3), np.uint8)) - mask
    known = np.zeros(grid.shape, bool)
    known[:, : grid.shape[1] // 2] = True
    grid.log_odds[(mask == 1) & known] = -2.0
    grid.log_odds[(walls == 1) & known] = 3.0
    free = np.argwhere((mask == 1) & known)
    start = grid.to_world(free[len(free) // 2][None])[0]
    return grid, Pose2D(float(start[0]), float(start[1]), 0.0)


def bench_replan(cycles: int) -> dict:
    grid, pose = half_known_mall()
    frontiers_d = default_registry().build("frontier_detector", "grid")
    planner = default_registry().build("planner", "signage-aware")
    results = {}
    for row, path_name, params in (
        ("astar", "astar", {}),
        ("astar clearance_m=2.5", "astar", {"clearance_m": 2.5}),
        ("ompl-informed-rrtstar", "ompl-informed-rrtstar", {}),
    ):
        path_planner = default_registry().build("path_planner", path_name, **params)
        times, found = [], 0
        for k in range(cycles):
            t0 = time.perf_counter()
            frontiers = frontiers_d.detect(grid, pose)
            goal = planner.select(pose, frontiers, [], np.array([pose.x + 50.0, pose.y + (k % 5) * 10.0]))
            path = path_planner.plan(grid, (pose.x, pose.y), goal.xy, 0.55) if goal else None
            times.append(time.perf_counter() - t0)
            found += path is not None
        results[row] = {
            "replan_ms_median": round(1000 * statistics.median(times), 1),
            "paths_found": f"{found}/{cycles}",
            "frontiers": len(frontiers),
        }
    results["map"] = {
        "size_m": [grid.shape[1] * grid.resolution, grid.shape[0] * grid.resolution],
        "cells": int(grid.log_odds.size),
    }
    return results


def rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096 / 2**20


def bench_memory(episode_s: float, config: Path, trace_python: bool = False) -> dict:
    """RSS every 60 simulated seconds; with ``trace_python`` also the traced Python heap and what grew in it."""
    import tracemalloc

    from sigframe import hookimpl
    from sigframe.config import load_config
    from sigframe.episode import Episode

    samples, snapshots = [], {}

    class Sampler:
        @hookimpl
        def sigframe_episode_step(self, episode, step):
            progress(step.t)

    cfg = load_config(config, [f"run.max_sim_time_s={episode_s}"])
    episode = Episode(cfg, observers=[Sampler()])
    if trace_python:
        tracemalloc.start(1)

    def progress(t):
        if int(t) % 60 == 0:
            row = [round(t), round(rss_mb(), 1)]
            if trace_python:
                row.append(round(tracemalloc.get_traced_memory()[0] / 2**20, 1))
                if t >= 120 and "warm" not in snapshots:
                    snapshots["warm"] = tracemalloc.take_snapshot()
            samples.append(tuple(row))

    try:
        metrics = episode.run()
    finally:
        episode.close()
    after_warmup = [row for row in samples if row[0] >= 120]
    out = {
        "columns": ["sim_s", "rss_mb"] + (["python_heap_mb"] if trace_python else []),
        "samples": samples,
        "rss_growth_mb_after_120s": round(after_warmup[-1][1] - after_warmup[0][1], 1)
        if len(after_warmup) > 1
        else None,
        "sim_time_s": metrics["sim_time_s"],
        "stop_reason": metrics["stop_reason"],
    }
    if trace_python and "warm" in snapshots:
        out["python_heap_growth_mb_after_120s"] = round(after_warmup[-1][2] - after_warmup[0][2], 1)
        grew = tracemalloc.take_snapshot().compare_to(snapshots["warm"], "lineno")[:8]
        out["python_heap_top_growth"] = [
            f"{d.traceback[0].filename}:{d.traceback[0].lineno} {d.size_diff / 2**20:+.2f} MB" for d in grew
        ]
        tracemalloc.stop()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=30)
    ap.add_argument("--memory-episode-s", type=float, default=900.0)
    ap.add_argument("--memory-config", type=Path, default=REPO / "examples" / "explore-scene2.yaml")
    ap.add_argument("--trace-python", action="store_true", help="also trace the Python heap (slower)")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    results = {"replan": bench_replan(args.cycles)}
    if args.memory_episode_s > 0:
        results["memory"] = bench_memory(args.memory_episode_s, args.memory_config, args.trace_python)
    print(json.dumps(results, indent=2, ensure_ascii=False))
    if args.json:
        args.json.write_text(json.dumps(results, indent=2, ensure_ascii=False))


if __name__ == "__main__":
    main()
