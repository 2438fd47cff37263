"""Replay benchmark: frames per second of a ROS 2 bag through the replay environment, and its memory.

    python benchmarks/speed_replay.py [--bag FILE.mcap | --record-s 600] [--agent-s 120] [--json out.json]

Without ``--bag`` it first records a scene2 episode of ``--record-s`` simulated
seconds (``sigframe run ... --record``). Then (1) the stream alone: every frame
of the bag read, synchronised and decoded (colour JPEG, depth, LiDAR), frames
per second and the resident set size every 50 frames (it must not grow with
the bag: messages are streamed, never loaded whole); (2) the whole agent on
the first ``--agent-s`` seconds of the bag (perception, mapping, recognition,
planning), frames per second. Medians on this machine; compare within a run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENE2_VENUE = REPO / "plugins" / "environments" / "sim_mall" / "data" / "scene2.venue.json"


def rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096 / 2**20


def record(bag: Path, sim_s: float) -> None:
    from sigframe.config import load_config
    from sigframe.harness.run import run_episode

    cfg = load_config(REPO / "examples" / "explore-scene2.yaml", [f"run.max_sim_time_s={sim_s}"])
    run_episode(cfg, bag.parent / "recorded", show_progress=False, record=bag)


def stream(bag: Path) -> dict:
    from sigframe_plugins.environments.replay import ReplayEnvironment

    env = ReplayEnvironment(ReplayEnvironment.Params(path=bag))
    samples, times = [], []
    try:
        t0 = time.perf_counter()
        env.reset()
        frames = 1
        while True:
            s = time.perf_counter()
            env.step(None, 1e-3)  # every frame of the bag
            if env.exhausted():
                break
            times.append(time.perf_counter() - s)
            frames += 1
            if frames % 50 == 0:
                samples.append((frames, round(rss_mb(), 1)))
        wall = time.perf_counter() - t0
    finally:
        env.close()
    return {
        "frames": frames,
        "wall_s": round(wall, 2),
        "frames_per_s": round(frames / wall, 1),
        "frame_ms_median": round(1000 * statistics.median(times), 2) if times else None,
        "rss_mb_first": samples[0][1] if samples else None,
        "rss_mb_last": samples[-1][1] if samples else None,
        "rss_samples": samples,
        "counts": env.counts,
    }


def agent(bag: Path, sim_s: float, out: Path) -> dict:
    from sigframe.config import load_config
    from sigframe.harness.run import run_episode

    cfg = load_config(
        REPO / "examples" / "replay.yaml",
        [
            f"environment.params.path={bag}",
            "venue.name=json",
            f"venue.params.path={SCENE2_VENUE}",
            f"run.max_sim_time_s={sim_s}",
        ],
    )
    metrics = run_episode(cfg, out, show_progress=False)
    frames = metrics["replay"]["frames"]
    return {
        "frames": frames,
        "wall_s": metrics["wall_time_s"],
        "frames_per_s": round(frames / metrics["wall_time_s"], 2),
        "realtime_factor": metrics["realtime_factor"],
        "perception_ms_median": metrics["perception_ms_median"],
        "landmarks_recognized": metrics["landmarks_recognized"],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bag", type=Path, default=None)
    ap.add_argument("--record-s", type=float, default=600.0)
    ap.add_argument("--agent-s", type=float, default=120.0)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bag = args.bag
        if bag is None:
            bag = Path(tmp) / "scene2.mcap"
            t = time.perf_counter()
            record(bag, args.record_s)
            print(
                f"recorded {args.record_s:.0f} s in {time.perf_counter() - t:.0f} s: {bag.stat().st_size / 2**20:.0f} MB"
            )
        result = {
            "bag": str(args.bag or f"scene2, {args.record_s:.0f} s recorded"),
            "bag_mb": round(bag.stat().st_size / 2**20, 1),
            "stream": stream(bag),
            "agent": agent(bag, args.agent_s, Path(tmp) / "replay"),
        }
    print(json.dumps(result, indent=2, ensure_ascii=False))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2, ensure_ascii=False))


if __name__ == "__main__":
    main()
