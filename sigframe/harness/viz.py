"""Pictures of worlds and sensor frames: top-down maps, depth, LiDAR."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon as PolygonPatch

from ..fonts import matplotlib_cjk_family
from ..truth import WorldTruth
from ..types import Observation, Pose2D


def world_summary(truth: WorldTruth, venue=None) -> dict:
    """Counts of a world (``sim show``'s world.json): shops, venue-map landmarks, signs, walkable area."""
    from shapely.geometry import Polygon

    walkable = sum(Polygon(r).area for r in truth.walkable) - sum(Polygon(r).area for r in truth.holes)
    names = set(venue.names) if venue is not None else {s.name for s in truth.shops}
    landmarks = [s.name for s in truth.shops if s.name in names]
    return {
        "name": truth.name,
        "shops": len(truth.shops),
        "landmarks": len(landmarks),
        "signs": sum(s.is_landmark for s in truth.signs),
        "other_texts": sum(not s.is_landmark for s in truth.signs),
        "walkable_m2": round(walkable, 1),
        "landmark_names": sorted(landmarks),
        "venue_map_names_not_in_world": sorted(names - {s.name for s in truth.shops}),
    }


def draw_world(
    truth: WorldTruth, out: str | Path, start: Pose2D | None = None, ax=None, landmarks: set[str] | None = None
) -> Path | None:
    """Top-down ground truth: walkable space, walls, shops with names, signs and their facing.

    ``landmarks``: the names the venue map shows, drawn bold on a darker shop (the others are shops off the map)."""
    family = matplotlib_cjk_family()
    fontkw = {"fontfamily": family} if family else {}
    own = ax is None
    if own:
        xs = [p[0] for ring in truth.walkable for p in ring]
        ys = [p[1] for ring in truth.walkable for p in ring]
        aspect = (max(ys) - min(ys) + 10) / (max(xs) - min(xs) + 10)
        fig, ax = plt.subplots(figsize=(13, max(4.0, min(13.0, 13 * aspect))), dpi=110)
    for ring in truth.walkable:
        ax.add_patch(PolygonPatch(ring, closed=True, fc="#f1f1ee", ec="none", zorder=0))
    for ring in truth.holes:
        ax.add_patch(PolygonPatch(ring, closed=True, fc="#888888", ec="none", zorder=1))
    for (ax_, ay), (bx, by) in truth.walls:
        ax.plot([ax_, bx], [ay, by], color="#444444", lw=1.0, zorder=2)
    many = len(truth.shops) > 40
    for shop in truth.shops:
        on_map = landmarks is None or shop.name in landmarks
        ax.add_patch(
            PolygonPatch(
                shop.polygon,
                closed=True,
                fc="#b9cde8" if on_map and landmarks else "#dfe7f2",
                ec="#9db0c9",
                lw=0.5,
                zorder=1,
            )
        )
        (fx, fy), (gx, gy) = shop.front
        ax.plot([fx, gx], [fy, gy], color="#2c7fb8", lw=2.5, zorder=3)
        cx = np.mean([p[0] for p in shop.polygon[:-1]])
        cy = np.mean([p[1] for p in shop.polygon[:-1]])
        ax.text(
            cx,
            cy,
            shop.name,
            ha="center",
            va="center",
            fontsize=5 if many else 8,
            zorder=5,
            color="#0b3d91" if on_map and landmarks else "#555555",
            **fontkw,
        )
    for sign in truth.signs:
        x, y, _ = sign.centre
        nx, ny = sign.normal
        colour = "#d62728" if sign.is_landmark else "#ff9f1c"
        ax.plot(
            [x - 0.5 * sign.width * ny, x + 0.5 * sign.width * ny],
            [y + 0.5 * sign.width * nx, y - 0.5 * sign.width * nx],
            color=colour,
            lw=3,
            zorder=4,
        )
        ax.annotate(
            "",
            xy=(x + 1.5 * nx, y + 1.5 * ny),
            xytext=(x, y),
            zorder=4,
            arrowprops={"arrowstyle": "->", "color": colour, "lw": 0.8},
        )
    if start is not None:
        ax.plot(start.x, start.y, "o", color="#2ca02c", ms=8, zorder=6)
        ax.annotate(
            "",
            xy=(start.x + 2 * math.cos(start.yaw), start.y + 2 * math.sin(start.yaw)),
            xytext=(start.x, start.y),
            arrowprops={"arrowstyle": "-|>", "color": "#2ca02c", "lw": 2},
            zorder=6,
        )
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    n_land = sum(s.is_landmark for s in truth.signs)
    shown = f", {sum(s.name in landmarks for s in truth.shops)} on the venue map (dark blue)" if landmarks else ""
    ax.set_title(
        f"{truth.name}: {len(truth.shops)} shops{shown}, {n_land} shop signs (red), "
        f"{len(truth.signs) - n_land} distractor texts (orange); simulated",
        fontsize=10,
    )
    if truth.attribution:
        ax.text(
            0.99, 0.01, truth.attribution, transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="#555"
        )
    if not own:
        return None
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out


def depth_image(depth: np.ndarray, max_m: float = 20.0) -> np.ndarray:
    """Depth (m, NaN = no return) as a turbo-coloured RGB image; no return is black."""
    cmap = matplotlib.colormaps["turbo"]
    d = np.nan_to_num(np.clip(depth / max_m, 0, 1), nan=0.0)
    rgb = (cmap(d)[..., :3] * 255).astype(np.uint8)
    rgb[~np.isfinite(depth)] = 0
    return rgb


def draw_lidar(obs: Observation, out: str | Path, radius: float = 25.0) -> Path:
    """LiDAR points of one scan, top-down in the LiDAR frame, coloured by height."""
    pts = obs.lidar_points if obs.lidar_points is not None else np.zeros((0, 3))
    fig, ax = plt.subplots(figsize=(6, 6), dpi=100)
    sc = ax.scatter(pts[:, 0], pts[:, 1], c=pts[:, 2], s=1, cmap="viridis", vmin=-1.0, vmax=3.5)
    ax.plot(0, 0, "r^", ms=8)
    ax.set_xlim(-radius, radius)
    ax.set_ylim(-radius, radius)
    ax.set_aspect("equal")
    ax.set_title(f"LiDAR, t={obs.t:.1f} s, {len(pts)} points (x forward)")
    fig.colorbar(sc, ax=ax, label="z (m, LiDAR frame)", shrink=0.8)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out


def draw_episode(episode, metrics: dict, out: str | Path, scorer=None) -> Path:
    """Trajectory over the true map (or, without truth, the robot's own occupancy grid), with recognised
    signs, the last frontiers and viewpoints, and the aligned venue map."""
    from ..alignment import venue_to_right_handed
    from ..mapping import FREE, OCCUPIED

    family = matplotlib_cjk_family()
    fontkw = {"fontfamily": family} if family else {}
    agent = episode.agent
    truth = episode.truth.truth() if episode.truth is not None else None
    grid = agent.grid
    if truth is not None:
        xs = [p[0] for ring in truth.walkable for p in ring]
        ys = [p[1] for ring in truth.walkable for p in ring]
    else:  # the part of the robot's own map that is known, with a margin
        rows, cols = grid.known_window(margin_cells=int(5 / grid.resolution))
        rows = rows if rows.stop > rows.start else slice(0, grid.shape[0])
        cols = cols if cols.stop > cols.start else slice(0, grid.shape[1])
        x0, y0 = grid.origin[0] + cols.start * grid.resolution, grid.origin[1] + rows.start * grid.resolution
        xs = [x0, grid.origin[0] + cols.stop * grid.resolution]
        ys = [y0, grid.origin[1] + rows.stop * grid.resolution]
    aspect = (max(ys) - min(ys) + 10) / (max(xs) - min(xs) + 10)
    fig, ax = plt.subplots(figsize=(13, max(4.0, min(13.0, 13 * aspect))), dpi=110)
    if truth is not None:
        draw_world(truth, None, ax=ax, landmarks=set(agent.venue.names))
        traj = (
            np.array([(x, y) for _, x, y, _ in scorer.true_trajectory]).reshape(-1, 2) if scorer else np.zeros((0, 2))
        )
        label = "trajectory (true)"
    else:
        state = grid.state()[rows, cols]
        img = np.full(state.shape, 0.75)
        img[state == FREE], img[state == OCCUPIED] = 1.0, 0.2
        ax.imshow(img, cmap="gray", vmin=0, vmax=1, origin="lower", extent=(xs[0], xs[1], ys[0], ys[1]))
        traj = np.array([(x, y) for _, x, y, _ in agent.trajectory]).reshape(-1, 2)
        label = "trajectory (odometry)"
    if len(traj):
        ax.plot(traj[:, 0], traj[:, 1], "-", color="#d62728", lw=2.0, zorder=7, label=label)
        ax.plot(*traj[0], "o", color="#2ca02c", ms=9, zorder=8, label="start")
    for r in agent.recognitions:
        right = scorer.is_right(r) if scorer is not None else None
        colour = "#000000" if right is False else "#2ca02c"
        ax.plot(r.centroid[0], r.centroid[1], "X" if right is False else "*", ms=14, zorder=9, color=colour)
        ax.annotate(
            f"{r.name} ({r.t:.0f} s)",
            r.centroid[:2],
            xytext=(6, -10),
            textcoords="offset points",
            fontsize=8,
            color="#000000" if right is False else "#1a6e1a",
            zorder=9,
            **fontkw,
        )
    if agent.goals.frontiers:
        f = np.array([fr.xy for fr in agent.goals.frontiers])
        ax.plot(f[:, 0], f[:, 1], "^", color="#9467bd", ms=6, zorder=8, label="frontiers (last)")
    if agent.goals.viewpoints:
        v = np.array([(vp.pose.x, vp.pose.y) for vp in agent.goals.viewpoints])
        ax.plot(v[:, 0], v[:, 1], "s", color="#17becf", ms=6, zorder=8, label="viewpoints (last)")
    T = agent.alignment
    if T is not None:
        venue = agent.venue
        pts = T.place(venue_to_right_handed([lm.position for lm in venue.landmarks], venue.frame))
        ax.plot(pts[:, 0], pts[:, 1], "P", color="#ff7f0e", ms=9, zorder=8, label="venue map, aligned")
        for lm, p in zip(venue.landmarks, pts):
            ax.annotate(lm.name, p, xytext=(4, 4), textcoords="offset points", fontsize=7, color="#b35900", **fontkw)
    ax.set_aspect("equal")
    ax.legend(loc="upper right", fontsize=8)
    planner = episode.cfg.component("planner").info.name
    found = metrics.get("signs_recognized")
    score = (
        f"{found}/{metrics['signs_total']} signs, {metrics['false_recognitions']} wrong"
        if found is not None
        else f"{len(metrics['landmarks_recognized'])}/{metrics['landmarks_on_map']} landmarks recognised (no truth)"
    )
    where = truth.name if truth is not None else episode.cfg.component("environment").info.name
    ax.set_title(
        f"{where} | {planner}: {score}, {metrics['sim_time_s']:.0f} s, stop: {metrics['stop_reason']}"
        + (" (simulated)" if truth is not None else ""),
        fontsize=10,
    )
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out
