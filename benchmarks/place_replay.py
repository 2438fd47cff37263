"""Where the venue map's alignment put a landmark as an episode went on, against its true sign (simulated).

    python benchmarks/place_replay.py /work/runs/gp15-con-s0-seed0 "Bibliothèque Kateb Yacine"

Reads a finished episode folder (``sigframe run ... --out DIR``: its resolved config and trajectory), builds
the world and the venue map again from the config, and after each recognition time up to the landmark's own
fits the config's aligner to every landmark found so far (each name at its latest grounding), printing where
the fit puts the landmark, the fit's standard deviation there and how far that is from the landmark's true
sign. It is how a landmark passed over near its predicted place is told apart: a map that put it wrongly, or a
search that looked at the wrong walls. The agent's own fits also leave out landmarks it dropped and take the
scale guess from every text instance seen; this replay does neither, so its places are close to, not equal
to, the agent's (``trajectory.json``'s ``subgoals`` hold where the agent put each g when it became g).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from sigframe.alignment import venue_to_right_handed
from sigframe.components import Kind
from sigframe.config import load_config
from sigframe.episode import Episode
from sigframe.errors import InputError
from sigframe.truth import require_truth


def found_by(recognitions: list[dict], t: float) -> tuple[list[str], list[list[float]]]:
    """The landmark ids recognised up to ``t`` (first recognition order) and each one's latest sign position."""
    ids: list[str] = []
    world: list[list[float]] = []
    for r in recognitions:
        if r["t"] > t:
            continue
        if r["landmark_id"] in ids:
            world[ids.index(r["landmark_id"])] = r["centroid"][:2]
        else:
            ids.append(r["landmark_id"])
            world.append(r["centroid"][:2])
    return ids, world


def replay(folder: Path, name: str) -> list[str]:
    for needed in ("config.resolved.yaml", "trajectory.json"):
        if not (folder / needed).exists():
            raise InputError(f"{folder}: no {needed}: not a finished episode folder")
    cfg = load_config(folder / "config.resolved.yaml", [])
    recognitions = json.loads((folder / "trajectory.json").read_text(encoding="utf-8"))["recognitions"]
    episode = Episode(cfg)  # for its venue map: the config's venue section where it has one, else the world's
    try:
        venue = episode.venue_map()
        truth = require_truth(episode.env, "the place replay").truth()
    finally:
        episode.env.close()
    names = {lm.name for lm in venue.landmarks}
    if name not in names:
        raise InputError(f"{name!r} is no landmark of the venue map of {folder} (it has: {', '.join(sorted(names))})")
    positions = venue_to_right_handed([lm.position for lm in venue.landmarks], venue.frame)
    venue_xy = {lm.id: np.asarray(p, float) for lm, p in zip(venue.landmarks, positions)}
    lid = venue.landmark(name).id
    signs = [s.centre[:2] for s in truth.landmark_signs_of(lid)]
    aligner = cfg.components[Kind.ALIGNER].build()
    all_map = np.array(list(venue_xy.values()))
    lines = [
        f"{name}: its sign{'s' if len(signs) > 1 else ''} at " + ", ".join(f"({x:.1f}, {y:.1f})" for x, y in signs)
    ]
    for t in sorted({r["t"] for r in recognitions}):
        ids, world = found_by(recognitions, t)
        if lid in ids:
            lines.append(f"t={t:7.1f} {name} recognised")
            break
        T = aligner.fit(np.array([venue_xy[i] for i in ids]), np.array(world), all_map, np.array(world))
        if T is None:
            continue
        place = T.place(venue_xy[lid])[0]
        std = float(T.position_std(venue_xy[lid])[0]) if T.covariance is not None else math.nan
        off = min(math.dist(place, s) for s in signs)
        lines.append(
            f"t={t:7.1f} landmarks {len(ids):2d}  place ({place[0]:7.1f}, {place[1]:7.1f})  "
            f"std {std:5.1f} m  off its true sign by {off:5.1f} m"
        )
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", type=Path, help="a finished episode folder (sigframe run --out)")
    parser.add_argument("name", help="the landmark's name on the venue map")
    args = parser.parse_args()
    try:
        print("\n".join(replay(args.folder, args.name)))
    except InputError as e:
        sys.exit(f"error: {e}")


if __name__ == "__main__":
    main()
