"""What the robot knew while it looked for a landmark: its own map round the landmark at given times (simulated).

    python benchmarks/map_probe.py examples/open-world/grand-place-k15.yaml --name "Bibliothèque Kateb Yacine" \
        --method ours-open-world-confirm --seed 0 --start 0 --at 560 620 689 --out out/map-probe

Runs the episode (runs are deterministic by seed) up to the last ``--at`` time and draws, at each, the
robot's occupancy grid within ``--radius`` of the landmark's true sign: the trajectory so far (odometry), the
frontiers and viewpoints of that replanning, the next landmark g of Eq. 3 with its standard deviation and
the place its sign is looked for at (``SignageAgent._looked_for_at``) with the unknown space g lies in
(``OccupancyGrid.unknown_region``, shaded: whether it is walled in), and the true sign (green star, from
the world's truth: this is a scoring view, not the agent's). It is how a landmark passed over on time is
traced to where the search went: a g deep in a big shop's block whose sign faces another side, a frontier
that would have led there left for one that led nowhere.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from recognition_probe import add_episode_arguments, episode_config  # beside this file

from sigframe.episode import Episode
from sigframe.errors import InputError
from sigframe.fonts import matplotlib_cjk_family
from sigframe.hookspecs import hookimpl
from sigframe.mapping import FREE, OCCUPIED
from sigframe.truth import require_truth


class MapProbe:
    """An episode plugin that draws the robot's map round ``name``'s true sign at each of ``times``."""

    def __init__(self, name: str, times: list[float], radius_m: float, out: Path) -> None:
        self.name, self.times, self.radius_m, self.out = name, sorted(times), radius_m, out
        self.written: list[Path] = []

    @hookimpl
    def sigframe_episode_step(self, episode, step):
        if self.times and step.t >= self.times[0]:
            self.times.pop(0)
            self.written.append(self._draw(episode, step.t))
        if not self.times:
            episode.request_stop("probe")

    def _draw(self, episode, t: float) -> Path:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        family = matplotlib_cjk_family()  # shop names may be CJK
        font = {"family": family} if family else {}
        agent, grid = episode.agent, episode.agent.grid
        truth = require_truth(episode.env, "the map probe").truth()
        lid = agent.venue.landmark(self.name).id
        signs = np.array([s.centre[:2] for s in truth.landmark_signs_of(lid)])
        centre = signs.mean(axis=0)
        rows, cols = grid.window_around(centre, self.radius_m)
        state = grid.state()[rows, cols]
        img = np.full(state.shape, 0.75)
        img[state == FREE], img[state == OCCUPIED] = 1.0, 0.1
        x0, y0 = grid.origin[0] + cols.start * grid.resolution, grid.origin[1] + rows.start * grid.resolution
        extent = (x0, x0 + state.shape[1] * grid.resolution, y0, y0 + state.shape[0] * grid.resolution)
        fig, ax = plt.subplots(figsize=(9, 9), dpi=90)
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="lower", extent=extent)
        path = np.array([(x, y) for _, x, y, _ in agent.trajectory]).reshape(-1, 2)
        ax.plot(path[:, 0], path[:, 1], "-", color="#d62728", lw=1.2, label="trajectory (odometry)")
        frontiers = np.array([f.xy for f in agent.goals.frontiers]).reshape(-1, 2)
        ax.plot(frontiers[:, 0], frontiers[:, 1], "^", color="#9467bd", ms=6, label="frontiers")
        views = np.array([(v.pose.x, v.pose.y) for v in agent.goals.viewpoints]).reshape(-1, 2)
        ax.plot(views[:, 0], views[:, 1], "s", color="#17becf", ms=6, label="viewpoints")
        if agent.subgoal is not None:
            g, std = np.asarray(agent.subgoal), agent.subgoal_std or 0.0
            next_name = agent.venue.landmark(agent.next_id).name
            ax.plot(*g, "P", color="#ff7f0e", ms=12, label=f"g: {next_name} (std {std:.1f} m)")
            ax.add_patch(plt.Circle(tuple(g), std, fill=False, color="#ff7f0e", lw=1.2))
            ax.plot(*agent._looked_for_at(g), "x", color="#ff7f0e", ms=12, mew=2, label="its sign looked for at")
            self._draw_region(ax, grid, g, agent.control.place_facade_walled_in, agent.goals.frontiers)
        ax.plot(signs[:, 0], signs[:, 1], "*", color="#2ca02c", ms=16, label=f"{self.name}'s sign (truth)")
        ax.set_xlim(extent[:2])
        ax.set_ylim(extent[2:])
        ax.set_aspect("equal")
        found = "found" if self.name in agent.signage.entries else "not found"
        ax.set_title(f"t = {t:.0f} s: {self.name} {found} (simulated)", **font)
        ax.legend(loc="upper right", prop={**font, "size": 8})
        self.out.mkdir(parents=True, exist_ok=True)
        png = self.out / f"map-{t:06.0f}.png"
        fig.savefig(png)
        plt.close(fig)
        return png

    @staticmethod
    def _draw_region(ax, grid, g: np.ndarray, walled_in_rule: bool, frontiers) -> None:
        """Shade the unknown space g lies in (OccupancyGrid.unknown_region, what walled_in judges) and say
        whether it is walled in with the planner's frontiers as the ways in."""
        from matplotlib.patches import Patch

        found = grid.unknown_region(g)
        if found is None:
            return
        region, _, (r0, c0), k = found
        side = k * grid.resolution
        x0, y0 = grid.origin[0] + c0 * grid.resolution, grid.origin[1] + r0 * grid.resolution
        extent = (x0, x0 + region.shape[1] * side, y0, y0 + region.shape[0] * side)
        shade = np.ma.masked_where(~region, np.ones(region.shape))
        ax.imshow(shade, cmap="autumn", alpha=0.25, origin="lower", extent=extent, interpolation="nearest")
        walled = grid.walled_in(g, [f.xy for f in frontiers])
        rule = "" if walled_in_rule else "; rule off"
        label = f"unknown space round g: {'walled in' if walled else 'a frontier leads in'}{rule}"
        ax.add_artist(ax.legend(handles=[Patch(color="#ff7f0e", alpha=0.25, label=label)], loc="lower left"))


def probe(argv: list[str] | None = None) -> list[Path]:
    """Run the probe of the command line ``argv``; the pictures it drew."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    add_episode_arguments(ap, "the venue map's landmark to look round")
    ap.add_argument("--at", type=float, nargs="+", required=True, help="simulated times to draw the map at (s)")
    ap.add_argument("--radius", type=float, default=45.0, help="half the side of the square drawn (m)")
    ap.add_argument("--out", type=Path, default=Path("out/map-probe"))
    args = ap.parse_args(argv)
    if any(t < 0 for t in args.at):
        raise InputError(f"--at: times must be >= 0 s, got {args.at}")
    watcher = MapProbe(args.name, args.at, args.radius, args.out)
    episode = Episode(episode_config(args), [watcher])
    names = {lm.name for lm in episode.venue_map().landmarks}
    if args.name not in names:
        episode.close()
        raise InputError(f"--name {args.name!r} is no landmark of {args.config}'s venue map (it has: {sorted(names)})")
    try:
        episode.run()
    finally:
        episode.close()
    return watcher.written


def main() -> None:
    try:
        print("\n".join(map(str, probe())))
    except InputError as e:
        sys.exit(f"error: {e}")


if __name__ == "__main__":
    main()
