"""Signage recognition recall (paper V-B, Table II), one harness for every recognizer.

A dataset is a folder with ``labels.csv`` (``file,text[,x0,y0,x1,y1]``) and
optionally ``names.txt`` / ``venue.json`` with the candidate names (default: the
distinct texts). Rows whose text is not a candidate are shops off the map (open
set). Without ``--dataset`` the paper's protocol is rendered in the simulated
mall: N shops on the map and N off it (names from the open-world pool, hard
negatives of the map's names included) x 5 views spread over 2-12 m and
0-70 deg, with pedestrians (occlusion) and distractor text; a view where a
wall, a corner or a person hides most of the sign is drawn again.

A view of a shop on the map counts for recall@k when its name is among the top
k and its score is >= gamma_recall. A view of a shop off the map is a false
accept when its top match scores >= gamma_recall. With a box, the query is the
largest detected region lying mostly on it (none: a miss, or a correct
rejection); without, a name's score is its best over all regions.
"""

from __future__ import annotations

import csv
import json
import logging
import math
import platform
import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..config import PipelineConfig, resolve_config
from ..errors import InputError
from ..imageio import read_image_bgr
from ..registry import Kind
from ..signage import TextEvidence
from ..truth import require_truth
from ..types import TextRegion

log = logging.getLogger(__name__)

_CALIBRATED = {  # open set: a calibrated probability, accepted at 0.5
    "name": "retrieval",
    "params": {"evidence": "visual+chars", "string_weight": 0.3, "calibrated": True, "gamma_recall": 0.5},
}
# The methods of Table II as config sections; `--config FILE` adds others.
DEFAULT_METHODS: dict[str, dict[str, Any]] = {
    "OCR + edit distance": {"recognizer": {"name": "ocr-edit"}},
    "FontRR": {"generator": {"name": "font"}, "recognizer": {"name": "retrieval"}},
    "SynthRR": {"generator": {"name": "synth"}, "recognizer": {"name": "retrieval"}},
    "SynthRR + chars": {
        "generator": {"name": "synth"},
        "recognizer": {"name": "retrieval", "params": {"evidence": "visual+chars"}},
    },
    "SynthRR + chars + string": {
        "generator": {"name": "synth"},
        "recognizer": {"name": "retrieval", "params": {"evidence": "visual+chars", "string_weight": 0.3}},
    },
    "SynthRR + chars + string, calibrated (open set)": {"generator": {"name": "synth"}, "recognizer": _CALIBRATED},
    "the same + zoomed second pass": {
        "spotter": {"name": "ppocr", "params": {"zoom_regions": 3}},
        "generator": {"name": "synth"},
        "recognizer": _CALIBRATED,
    },
    "the same + arched text read along its arc": {
        "spotter": {"name": "ppocr", "params": {"zoom_regions": 3, "arc_regions": 3, "det_score_mode": "slow"}},
        "generator": {"name": "synth"},
        "recognizer": _CALIBRATED,
    },
    "the same + a name read whole with more text rejected": {
        "spotter": {"name": "ppocr", "params": {"zoom_regions": 3, "arc_regions": 3, "det_score_mode": "slow"}},
        "generator": {"name": "synth"},
        "recognizer": {**_CALIBRATED, "params": {**_CALIBRATED["params"], "surplus_max": 0.2}},
    },
}


@dataclass(frozen=True)
class View:
    file: Path
    text: str
    box: tuple[float, float, float, float] | None
    on_map: bool = True  # False: a shop whose name is not a candidate (open set)


def read_dataset(folder: Path) -> tuple[list[View], list[str]]:
    """Views and candidate names of a recognition dataset folder."""
    folder = Path(folder)
    labels = folder / "labels.csv"
    if not labels.exists():
        raise InputError(f"{folder}: no labels.csv (columns file,text[,x0,y0,x1,y1])")
    views = []
    with labels.open(encoding="utf-8") as fh:
        reader = csv.DictReader(fh)
        if not reader.fieldnames or not {"file", "text"} <= set(reader.fieldnames):
            raise InputError(f"{labels}: needs columns file,text (has {reader.fieldnames})")
        for line, row in enumerate(reader, start=2):
            path = folder / row["file"]
            if not path.exists():
                raise InputError(f"{labels}:{line}: {row['file']} does not exist")
            text = " ".join((row["text"] or "").split())
            if not text:
                raise InputError(f"{labels}:{line}: empty text")
            box = None
            if all(row.get(k) not in (None, "") for k in ("x0", "y0", "x1", "y1")):
                try:
                    box = tuple(float(row[k]) for k in ("x0", "y0", "x1", "y1"))
                except ValueError:
                    raise InputError(f"{labels}:{line}: box values must be numbers") from None
            views.append(View(path, text, box))
    if not views:
        raise InputError(f"{labels}: no rows")
    names = None
    if (folder / "names.txt").exists():
        names = [
            " ".join(n.split()) for n in (folder / "names.txt").read_text(encoding="utf-8").splitlines() if n.strip()
        ]
    elif (folder / "venue.json").exists():
        from ..venue.model import VenueMap

        names = VenueMap.read_json(folder / "venue.json").names
    names = names or list(dict.fromkeys(v.text for v in views))
    candidates = set(names)
    views = [replace(v, on_map=v.text in candidates) for v in views]
    off = sorted({v.text for v in views if not v.on_map})
    if off:
        log.info(
            "%s: %d rows show %d shops that are not candidates (off the map): %s",
            folder,
            sum(not v.on_map for v in views),
            len(off),
            ", ".join(off[:10]) + (" ..." if len(off) > 10 else ""),
        )
    if not any(v.on_map for v in views):
        raise InputError(f"{folder}: no row shows a candidate name ({len(names)} candidates); nothing to recall")
    return views, names


def render_protocol_dataset(
    out: Path,
    shops: int = 18,
    views_per_shop: int = 5,
    seed: int = 0,
    environment: dict | None = None,
    offmap_shops: int | None = None,
) -> Path:
    """The paper's protocol in the simulated mall, written as a dataset folder.

    Default world: a procedural mall of ``shops`` shops on the map and ``offmap_shops`` (default as many) off it,
    named from the open-world pool with hard negatives of the map's names. With ``environment``, its venue map's
    names are the candidates and its other shops are off the map. ``names.txt`` lists the candidates."""

    if environment is None:
        from sigframe_plugins.environments.sim_mall.names import offmap_names, shop_names

        rng_names = np.random.default_rng([seed, 0x0FF])
        on_map = shop_names(rng_names, shops)
        off_map = offmap_names(on_map, shops if offmap_shops is None else offmap_shops, rng_names)
        environment = {
            "name": "sim-mall",
            "params": {
                "world": {
                    "source": "procedural",
                    "shops": len(on_map) + len(off_map),
                    "shop_names": on_map + off_map,
                    "seed": seed,
                    "pedestrians": 10,
                },
                "venue_map": {"source": "generated", "landmark_count": None},
            },
        }
    else:
        on_map = None
    cfg = resolve_config({"environment": environment}, source="bench recall")
    env = cfg.component(Kind.ENVIRONMENT).build()
    rng = np.random.default_rng(seed)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    try:
        env.reset(seed)
        candidates = on_map if on_map is not None else env.venue_map().names
        truth = require_truth(env, "the recall protocol").truth()
        main_signs = [s for s in truth.landmark_signs if s.id.startswith("sign_")] or truth.landmark_signs
        for sign in main_signs:
            rows += _views_of(env, sign, views_per_shop, rng, out)
    finally:
        env.close()
    with (out / "labels.csv").open("w", encoding="utf-8", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["file", "text", "x0", "y0", "x1", "y1", "distance_m", "angle_deg"])
        w.writerows(rows)
    (out / "names.txt").write_text("\n".join(candidates) + "\n", encoding="utf-8")
    return out


def _views_of(env, sign, count: int, rng: np.random.Generator, out: Path, tries: int = 60) -> list[list]:
    """Up to ``count`` views of ``sign`` at 2-12 m and 0-70 deg, saved as images; their labels.csv rows."""
    from PIL import Image

    rows: list[list] = []
    for _ in range(tries):
        if len(rows) >= count:
            break
        dist = rng.uniform(2.0, 12.0)
        angle = rng.uniform(0.0, 70.0) * rng.choice([-1, 1])
        pose = sign.viewing_pose(dist, angle, yaw_offset=rng.normal(0, math.radians(8)))  # not always centred
        try:
            obs = env.set_pose(pose)
        except InputError:
            continue
        box = _project_box(sign, obs)
        if box is None or not _mostly_unoccluded(env, sign, box):
            continue
        name = f"{sign.shop_id}_{len(rows)}.png"
        Image.fromarray(obs.rgb).save(out / name)
        rows.append([name, sign.text, *[round(v, 1) for v in box], round(dist, 2), round(abs(angle), 1)])
    return rows


def _mostly_unoccluded(env, sign, box, min_share: float = 0.25) -> bool:
    """The sign's pixels in the segmentation cover at least ``min_share`` of its image box (a corner, a wall or a
    pedestrian hiding most of it makes it no view of the sign); True where the environment cannot say."""
    visible = getattr(env, "visible_signs", None)
    if visible is None:
        return True
    x0, y0, x1, y1 = box
    return visible().get(sign.id, 0) >= min_share * (x1 - x0) * (y1 - y0)


def _project_box(sign, obs, min_inside: float = 0.6):
    """The sign's image box from its corners; None if less than ``min_inside`` of it is in view."""
    nx, ny = sign.normal
    tx, ty = -ny, nx
    x, y, z = sign.centre
    corners = [
        (x + sx * tx * sign.width / 2, y + sx * ty * sign.width / 2, z + sz * sign.height / 2)
        for sx in (-1, 1)
        for sz in (-1, 1)
    ]
    T = np.linalg.inv(obs.world_T_camera)
    K = obs.intrinsics.matrix()
    uv = []
    for c in corners:
        p = T @ np.array([*c, 1.0])
        if p[2] <= 0.1:
            return None
        q = K @ p[:3]
        uv.append(q[:2] / q[2])
    uv = np.array(uv)
    x0, y0 = uv.min(axis=0)
    x1, y1 = uv.max(axis=0)
    W, H = obs.intrinsics.width, obs.intrinsics.height
    full = (x1 - x0) * (y1 - y0)
    cx0, cy0, cx1, cy1 = max(x0, 0), max(y0, 0), min(x1, W), min(y1, H)
    inside = max(0, cx1 - cx0) * max(0, cy1 - cy0)
    if full <= 0 or inside / full < min_inside:
        return None
    return cx0, cy0, cx1, cy1


def _overlap(region: TextRegion, box) -> float:
    x0, y0, x1, y1 = region.box
    bx0, by0, bx1, by1 = box
    inter = max(0, min(x1, bx1) - max(x0, bx0)) * max(0, min(y1, by1) - max(y0, by0))
    return inter / max(1e-6, (x1 - x0) * (y1 - y0))  # the share of the region on the sign


def method_configs(extra: list[Path] | None) -> dict[str, PipelineConfig]:
    """Table II's methods (default) or the given config files; every one gets the ppocr spotter."""
    from ..config import load_config

    out = {}
    if extra:
        for path in extra:
            cfg = load_config(path)
            out[path.stem] = cfg
        return out
    for label, sections in DEFAULT_METHODS.items():
        data = {"spotter": {"name": "ppocr"}, **sections}
        out[label] = resolve_config(data, source=f"bench recall: {label}")
    return out


def run_recall(views: list[View], names: list[str], methods: dict[str, PipelineConfig]) -> dict[str, Any]:
    results: dict[str, Any] = {}
    spotted: dict[str, list[list[TextRegion]]] = {}
    spot_times: dict[str, list[float]] = {}
    for label, cfg in methods.items():
        spotter_spec = cfg.component(Kind.SPOTTER)
        key = spotter_spec.info.name + repr(spotter_spec.params)
        spotter = spotter_spec.build()
        if key not in spotted:  # spot each image once per spotter
            regions, times = [], []
            for v in views:
                rgb = read_image_bgr(v.file, what="dataset image")[..., ::-1].copy()
                t0 = time.perf_counter()
                regions.append(spotter.spot(rgb))
                times.append(time.perf_counter() - t0)
            spotted[key], spot_times[key] = regions, times
        recognizer = cfg.component(Kind.RECOGNIZER).build()
        generator = cfg.component(Kind.GENERATOR).build() if Kind.GENERATOR in cfg.components else None
        t0 = time.perf_counter()
        recognizer.prepare(names, spotter, generator)
        prep = time.perf_counter() - t0
        rank_times, per_view = [], []
        for v, regions in zip(views, spotted[key]):
            t0 = time.perf_counter()
            ranked = _rank_view(recognizer, regions, v.box)
            rank_times.append(time.perf_counter() - t0)
            per_view.append(
                {
                    "file": v.file.name,
                    "text": v.text,
                    "on_map": v.on_map,
                    "top": [(m.name, round(m.score, 4)) for m in ranked[:2]],
                }
            )
        gamma = recognizer.params.gamma_recall
        frame_s = statistics.median(s + r for s, r in zip(spot_times[key], rank_times))
        results[label] = {
            **open_set_rates(per_view, gamma),
            "gamma_recall": gamma,
            "prior_build_s": round(prep, 3),
            "fps": round(1.0 / frame_s, 2) if frame_s > 0 else None,
            "spot_ms_median": round(1000 * statistics.median(spot_times[key]), 1),
            "rank_ms_median": round(1000 * statistics.median(rank_times), 2),
            "recognizer": cfg.component(Kind.RECOGNIZER).info.name,
            "generator": generator.name if generator else None,
            "per_view": per_view,
        }
    return results


def open_set_rates(per_view: list[dict], threshold: float) -> dict[str, Any]:
    """recall@1/@2 over the views of shops on the map, false_accept over the views of shops off it, at
    ``threshold``: a view's match counts only if it scores at least that (None: no view of that kind)."""
    on = [v for v in per_view if v["on_map"]]
    off = [v for v in per_view if not v["on_map"]]

    def hit(v, k):
        return any(name == v["text"] and score >= threshold for name, score in v["top"][:k])

    return {
        "recall@1": sum(hit(v, 1) for v in on) / len(on) if on else None,
        "recall@2": sum(hit(v, 2) for v in on) / len(on) if on else None,
        "false_accept": sum(bool(v["top"]) and v["top"][0][1] >= threshold for v in off) / len(off) if off else None,
        "views": len(on),
        "offmap_views": len(off),
    }


def operating_curve(per_view: list[dict]) -> list[tuple[float, float, float]]:
    """(threshold, recall@1, false_accept) at every top score that occurs: the precision-recall trade-off."""
    scores = sorted({v["top"][0][1] for v in per_view if v["top"]} | {float("inf")})
    return [(t, r["recall@1"], r["false_accept"]) for t in scores for r in [open_set_rates(per_view, t)]]


def _rank_view(recognizer, regions: list[TextRegion], box):
    if not regions:
        return []
    if box is not None:
        on_sign = [r for r in regions if _overlap(r, box) > 0.3]
        if not on_sign:
            return []  # the sign was not detected
        # the sign's name is its largest text (a sub-line such as "SINCE 1998" is smaller)
        return recognizer.rank(TextEvidence.of(max(on_sign, key=lambda r: r.area)))
    scores: dict[str, float] = {}
    for r in regions:
        for m in recognizer.rank(TextEvidence.of(r)):
            scores[m.name] = max(scores.get(m.name, -1.0), m.score)
    from ..signage import top_k

    return top_k(scores, len(scores))


def write_report(results: dict[str, Any], dataset: dict[str, Any], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    out.mkdir(parents=True, exist_ok=True)
    doc = {
        "recognizers": {k: {kk: vv for kk, vv in v.items() if kk != "per_view"} for k, v in results.items()},
        "dataset": dataset,
        "machine": {
            "platform": platform.platform(),
            "processor": platform.processor(),
            "python": platform.python_version(),
        },
    }
    (out / "results.json").write_text(json.dumps(doc, ensure_ascii=False, indent=2), encoding="utf-8")
    (out / "per_view.json").write_text(
        json.dumps({k: v["per_view"] for k, v in results.items()}, ensure_ascii=False, indent=1), encoding="utf-8"
    )
    open_set = any(r["offmap_views"] for r in results.values())
    head = f"{dataset['views']} views of shops on the map"
    if open_set:
        head += f", {dataset['offmap_views']} of shops off it"
    lines = [
        f"Recall rates of signage recognition ({head}, {dataset['names']} candidate names; {dataset['source']})",
        "",
        "| Methods | Recall@1 | Recall@2 | false accept (off-map views) | gamma_recall | prior build (s) "
        "| frames/s (spot + rank, 640x480) |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, r in results.items():
        lines.append(
            f"| {label} | {_percent(r['recall@1'])} | {_percent(r['recall@2'])} | {_percent(r['false_accept'])} "
            f"| {r['gamma_recall']:g} "
            f"| {r['prior_build_s']:.1f} | {r['fps']} |"
        )
    (out / "table.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    _plot_recall(results, dataset, out / "recall.png")
    if open_set:
        _plot_operating_curves(results, dataset, out / "open_set.png")


def _percent(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}%"


def _plot_recall(results: dict[str, Any], dataset: dict[str, Any], path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 3.5), dpi=110)
    labels = list(results)
    x = np.arange(len(labels))
    ax.bar(x - 0.2, [results[k]["recall@1"] or 0.0 for k in labels], 0.4, label="recall@1")
    ax.bar(x + 0.2, [results[k]["recall@2"] or 0.0 for k in labels], 0.4, label="recall@2")
    ax.set_xticks(x, labels, rotation=15, ha="right", fontsize=8)
    ax.set_ylim(0, 1)
    ax.set_ylabel("recall")
    ax.set_title(f"Signage recognition recall ({dataset['source']})", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _plot_operating_curves(results: dict[str, Any], dataset: dict[str, Any], path: Path) -> None:
    """Recall@1 against false accepts as the threshold moves, one curve per recognizer; a dot at its gamma."""
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.5, 4.5), dpi=110)
    for label, r in results.items():
        curve = operating_curve(r["per_view"])
        (line,) = ax.step([c[2] for c in curve], [c[1] for c in curve], where="post", label=label)
        ax.plot([r["false_accept"]], [r["recall@1"]], "o", color=line.get_color())
    ax.set_xlabel("false accept (share of off-map views accepted as a landmark)")
    ax.set_ylabel("recall@1 (views of shops on the map)")
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.set_title(f"Open-set operating curves; dots: each recognizer's gamma_recall\n{dataset['source']}", fontsize=8)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
