"""Soak benchmark: one long episode, RSS and wall time per simulated minute (memory must stay flat).

    python benchmarks/soak_episode.py [--config examples/explore-grand-place.yaml] [--sim-s 3600] [--json out.json]

Samples the process's resident set size and the wall time at every simulated
minute through an episode observer, and reports the RSS growth after the
first ``--warmup-s`` simulated seconds (priors, world and renderer are built by
then) as MB per simulated hour. An episode that ends early (every landmark
found, or explored) is reported as such; planning failures do not end it
(``run.stuck_limit`` is raised by default: this measures memory, not search). Numbers are for the machine it runs
on: a shared, noisy one here; wall times are medians per simulated minute.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def rss_mb() -> float:
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * 4096 / 2**20


def soak(config: Path, sim_s: float, warmup_s: float, overrides: list[str]) -> dict:
    from sigframe import hookimpl
    from sigframe.config import load_config
    from sigframe.episode import Episode

    samples: list[tuple[float, float, float]] = []  # sim s, wall s, rss MB
    wall0 = time.perf_counter()

    class Sampler:
        @hookimpl
        def sigframe_episode_step(self, episode, step):
            if not samples or step.t - samples[-1][0] >= 60.0 - 1e-6:
                samples.append((round(step.t, 1), round(time.perf_counter() - wall0, 1), round(rss_mb(), 1)))

    cfg = load_config(config, [f"run.max_sim_time_s={sim_s}", *overrides])
    episode = Episode(cfg, observers=[Sampler()])
    try:
        metrics = episode.run()
    finally:
        episode.close()
    after = [s for s in samples if s[0] >= warmup_s]
    per_minute = [b[1] - a[1] for a, b in zip(samples[1:], samples[2:])]  # the first minute holds the set-up
    growth = None
    if len(after) > 1 and after[-1][0] > after[0][0]:
        growth = round((after[-1][2] - after[0][2]) / ((after[-1][0] - after[0][0]) / 3600.0), 1)
    return {
        "config": str(config),
        "sim_time_s": metrics["sim_time_s"],
        "stop_reason": metrics["stop_reason"],
        "wall_time_s": metrics["wall_time_s"],
        "realtime_factor": metrics["realtime_factor"],
        "wall_s_per_sim_minute_median": round(statistics.median(per_minute), 2) if per_minute else None,
        "rss_mb_at_warmup": after[0][2] if after else None,
        "rss_mb_at_end": samples[-1][2] if samples else None,
        "rss_growth_mb_per_sim_hour_after_warmup": growth,
        "columns": ["sim_s", "wall_s", "rss_mb"],
        "samples": samples,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=REPO / "examples" / "explore-grand-place.yaml")
    ap.add_argument("--sim-s", type=float, default=3600.0)
    ap.add_argument("--warmup-s", type=float, default=300.0, help="RSS growth is measured after this")
    ap.add_argument(
        "--set",
        dest="overrides",
        action="append",
        default=None,
        metavar="KEY=VALUE",
        help="config overrides (default: run.stuck_limit=10000, so the episode lasts the hour "
        "even where planning fails for long)",
    )
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    overrides = args.overrides if args.overrides is not None else ["run.stuck_limit=10000"]
    result = soak(args.config, args.sim_s, args.warmup_s, overrides)
    print(json.dumps(result, indent=2, ensure_ascii=False))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2, ensure_ascii=False))


if __name__ == "__main__":
    main()
