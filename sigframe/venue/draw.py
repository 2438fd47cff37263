"""Pictures of venue maps with their topological graph and landmark route."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Polygon as PolygonPatch

from ..fonts import matplotlib_cjk_family
from ..imageio import read_image_bgr
from .model import VenueMap
from .topology import LandmarkRoute


def draw_venue(venue: VenueMap, route: LandmarkRoute | None, out: str | Path, title: str | None = None) -> Path:
    """Draw the map (its image, or footprints and outlines), graph edges and the route, to PNG."""
    family = matplotlib_cjk_family()
    fontkw = {"fontfamily": family} if family else {}
    if venue.frame == "image" and venue.image_size:
        w, h = venue.image_size
        fig, ax = plt.subplots(figsize=(12, 12 * h / w), dpi=110)
    else:
        fig, ax = plt.subplots(figsize=(12, 9), dpi=110)
    if venue.frame == "image" and venue.image and Path(venue.image).exists():
        img = read_image_bgr(venue.image)[..., ::-1]
        ax.imshow(img, alpha=0.55)
    for poly in venue.outlines:
        ax.add_patch(PolygonPatch(poly, closed=True, fc="#eeeeee", ec="#bbbbbb", lw=0.6, zorder=0))
    for lm in venue.landmarks:
        if lm.footprint:
            ax.add_patch(PolygonPatch(lm.footprint, closed=True, fc="#dde8f5", ec="#7a9cc6", lw=0.6, zorder=1))
        if lm.label_box:
            x0, y0, x1, y1 = lm.label_box
            ax.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="#2a7fff", lw=1, zorder=2))
    pos = {lm.id: lm.position for lm in venue.landmarks}
    if route is not None:
        for a, b, joined in route.graph.edges(data="joined"):
            (xa, ya), (xb, yb) = pos[a], pos[b]
            ax.plot([xa, xb], [ya, yb], ls="--" if joined else "-", color="#999999", lw=1.0, zorder=3)
        for a, b in zip(route.order, route.order[1:]):
            ax.annotate(
                "",
                xy=pos[b],
                xytext=pos[a],
                zorder=4,
                arrowprops={"arrowstyle": "-|>", "color": "#d62728", "lw": 2.0, "shrinkA": 6, "shrinkB": 6},
            )
    order = {lid: k + 1 for k, lid in enumerate(route.order)} if route else {}
    many = len(venue.landmarks) > 40
    for lm in venue.landmarks:
        x, y = lm.position
        first = route is not None and lm.id == route.order[0]
        ax.plot(x, y, "o", ms=9 if first else 6, color="#2ca02c" if first else "#1f3b73", zorder=5)
        label = f"{order[lm.id]}. {lm.name}" if lm.id in order else lm.name
        ax.annotate(
            label,
            (x, y),
            xytext=(5, 5),
            textcoords="offset points",
            fontsize=6 if many else 10,
            zorder=6,
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.75},
            **fontkw,
        )
    if venue.frame == "image":
        if venue.image_size:
            ax.set_xlim(0, venue.image_size[0])
            ax.set_ylim(venue.image_size[1], 0)
        else:
            ax.invert_yaxis()
        ax.set_xlabel("x (px)")
        ax.set_ylabel("y (px)")
    else:
        ax.set_xlabel("x east (m)")
        ax.set_ylabel("y north (m)")
        ax.autoscale_view()
    ax.set_aspect("equal")
    heading = title or Path(venue.source).name
    if route is not None:
        joined = sum(1 for *_, j in route.graph.edges(data="joined") if j)
        heading += (
            f"  |  {len(venue.landmarks)} landmarks, {route.graph.number_of_edges()} edges "
            f"({joined} joining), route length {route.length:.0f} {'px' if venue.frame == 'image' else 'm'}"
        )
    ax.set_title(heading, fontsize=10, **fontkw)
    if venue.attribution:
        ax.text(
            0.99, 0.01, venue.attribution, transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="#555555"
        )
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out)
    plt.close(fig)
    return out
