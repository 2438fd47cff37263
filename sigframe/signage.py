"""Signage understanding (paper IV-B): prior pools, text instances, the signage map.

- :class:`PriorPool`: the prior features pool D_e, the spotter's features of
  every generated prior image of every landmark name, cached on disk by
  (spotter fingerprint, generator fingerprint, name).
- :class:`TextInstance`: a 3D text instance R^3D of the text bank B with its
  running-mean feature e^3D (Eq. 2).
- :func:`candidate_names`: NN(G, tau_{t-1}, h) of Eq. 1 as a set of names.
- :class:`SignageMap`: recognised landmarks grounded in the world.
"""

from __future__ import annotations

import hashlib
import json
import logging
import unicodedata
from collections.abc import Collection, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .cache import cache_dir, cached_file
from .errors import InputError
from .types import TextRegion

if TYPE_CHECKING:
    import networkx as nx

    from .components import Generator, Spotter

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Match:
    """A candidate landmark name and its recognition score s_phi."""

    name: str
    score: float


@dataclass(frozen=True)
class TextEvidence:
    """What a recognizer sees of one text instance: features and the spotter's readings."""

    feature: np.ndarray
    char_probs: np.ndarray | None
    texts: tuple[tuple[str, float], ...]
    crop: np.ndarray | None = None  # the best view's image, for image-level recognizers

    @classmethod
    def of(cls, region: TextRegion) -> TextEvidence:
        return cls(region.feature, region.char_probs, ((region.text, region.score),), region.crop)


@dataclass
class PriorEntry:
    name: str
    features: np.ndarray  # (M, D), one row per prior image
    char_probs: np.ndarray  # (M, C)


class PriorPool:
    """D_e: spotter features of the prior images of every landmark name."""

    def __init__(self, entries: dict[str, PriorEntry], build_seconds: float = 0.0) -> None:
        self.entries = entries
        self.build_seconds = build_seconds

    @property
    def names(self) -> list[str]:
        return list(self.entries)

    @classmethod
    def build(cls, names: Iterable[str], spotter: Spotter, generator: Generator, use_cache: bool = True) -> PriorPool:
        import time

        t0 = time.perf_counter()
        entries: dict[str, PriorEntry] = {}
        keys = f"{spotter.fingerprint()}|{generator.fingerprint()}" if use_cache else ""
        for name in dict.fromkeys(names):
            entry = _cached_entry(name, spotter, generator, keys) if use_cache else _describe(name, spotter, generator)
            if entry is not None:
                entries[name] = entry
        if not entries:
            raise InputError("no prior could be built for any landmark name (the spotter found no text in them)")
        return cls(entries, time.perf_counter() - t0)


def _describe(name: str, spotter: Spotter, generator: Generator) -> PriorEntry | None:
    feats, probs = [], []
    for img in generator.generate(name):
        regions = spotter.spot(img)
        if not regions:
            continue
        # the prior image's main text: its largest region (the paper keeps the
        # features only, not the recognised string)
        main = max(regions, key=lambda r: r.area)
        feats.append(main.feature)
        probs.append(main.char_probs if main.char_probs is not None else np.zeros(1, np.float32))
    if not feats:
        log.warning("no text found in the %s priors of %r; the name gets no prior", generator.name, name)
        return None
    return PriorEntry(name, np.stack(feats), np.stack(probs))


def _cached_entry(name: str, spotter: Spotter, generator: Generator, keys: str) -> PriorEntry | None:
    """The name's priors from the cache (validated, rebuilt when bad); None when no prior has text in it."""
    key = hashlib.sha256(f"{keys}|{name}".encode()).hexdigest()[:32]
    path = cache_dir() / "priors" / f"{key}.npz"
    built: list[PriorEntry | None] = []

    def build(tmp: Path) -> None:
        entry = _describe(name, spotter, generator)
        built.append(entry)
        empty = np.zeros((0, 0), np.float32)
        np.savez(
            tmp,
            key=np.array(key),
            name=np.array(name),
            features=entry.features if entry else empty,
            char_probs=entry.char_probs if entry else empty,
        )

    def validate(p: Path) -> None:
        read_prior_entry(p, key, name)

    cached_file(path, build, validate, "prior features")
    return built[0] if built else read_prior_entry(path, key, name)


def read_prior_entry(path: Path, key: str, name: str) -> PriorEntry | None:
    """A cached prior entry, checked: its key and name, 2-D finite arrays with one row per prior image.

    None for an entry that records "no text in these priors"; ValueError for a bad file."""
    with np.load(path, allow_pickle=False) as data:
        if str(data["key"]) != key or str(data["name"]) != name:
            raise ValueError(f"holds {str(data['name'])!r} under key {data['key']!s}, not {name!r} under {key}")
        features, probs = data["features"], data["char_probs"]
    if features.ndim != 2 or probs.ndim != 2 or len(features) != len(probs):
        raise ValueError(f"features {features.shape} and char_probs {probs.shape} do not match")
    if not (np.all(np.isfinite(features)) and np.all(np.isfinite(probs))):
        raise ValueError("non-finite values")
    return PriorEntry(name, features, probs) if len(features) else None


def candidate_names(graph: nx.Graph, last_landmark: str | None, h: int) -> set[str] | None:
    """Names of NN(G, tau_{t-1}, h) (Eq. 1); None (all names) before any landmark is recognised."""
    if last_landmark is None:
        return None
    from .venue.topology import hop_neighbours

    return {graph.nodes[n]["name"] for n in hop_neighbours(graph, last_landmark, h)}


# ---------------------------------------------------------------- 3D text instances


VIEWS_KEPT = 100  # TextInstance.views counts frames up to this, the most run.recognition_min_views can ask


@dataclass
class TextInstance:
    """R^3D_j of the text bank: merged 3D text regions and their mean feature (Eq. 2)."""

    id: int
    centroid: np.ndarray  # (3,) world, metres: mean of the member regions' centres
    feature: np.ndarray  # e^3D_j, running mean (renormalised for cosine)
    char_probs: np.ndarray | None
    n: int = 1
    texts: list[tuple[str, float]] = field(default_factory=list)
    normal: np.ndarray | None = None  # (2,) floor plane, from the sign back towards where it was read (mean)
    first_seen: float = 0.0
    last_seen: float = 0.0
    best_region_px: float = 0.0  # largest image area this text was seen with
    crop_jpeg: bytes | None = None  # the image of that largest view, JPEG: the bank grows with the venue's text
    best_score: float | None = None  # highest recognition score this instance got (s_v of its viewpoint)
    best_name: str | None = None  # the landmark name that score was for
    # times of the frames it was seen in (views, not regions), kept up to VIEWS_KEPT: a sign read for an hour
    # must not grow the bank
    seen_at: set[float] = field(default_factory=set)

    @property
    def views(self) -> int:
        """How many frames this text was seen in, up to about VIEWS_KEPT (at least one: an instance is made from
        a view)."""
        return max(1, len(self.seen_at))

    def note_match(self, name: str, score: float) -> None:
        """Keep the best (name, score) any recognition gave this instance."""
        if self.best_score is None or score > self.best_score:
            self.best_name, self.best_score = name, score

    @property
    def crop(self) -> np.ndarray | None:
        """The best view's image (RGB), decoded from ``crop_jpeg``."""
        if self.crop_jpeg is None:
            return None
        import cv2

        bgr = cv2.imdecode(np.frombuffer(self.crop_jpeg, np.uint8), cv2.IMREAD_COLOR)
        return np.ascontiguousarray(bgr[..., ::-1])

    def evidence(self) -> TextEvidence:
        f = self.feature / (np.linalg.norm(self.feature) or 1.0)
        p = None if self.char_probs is None else self.char_probs / (np.linalg.norm(self.char_probs) or 1.0)
        best = sorted(self.texts, key=lambda t: -t[1])[:5]
        return TextEvidence(f, p, tuple(best), self.crop)

    def absorb(self, other: TextInstance) -> None:
        """Eq. 2 generalised to merging two instances: weighted by their observation counts."""
        total = self.n + other.n
        self.centroid = (self.n * self.centroid + other.n * other.centroid) / total
        self.feature = (self.n * self.feature + other.n * other.feature) / total
        if self.char_probs is not None and other.char_probs is not None:
            self.char_probs = (self.n * self.char_probs + other.n * other.char_probs) / total
        if other.normal is not None:
            self.normal = (
                other.normal if self.normal is None else (self.n * self.normal + other.n * other.normal) / total
            )
        self.n = total
        self.texts.extend(other.texts)
        self.texts = sorted(self.texts, key=lambda t: -t[1])[:20]
        if len(self.seen_at) < VIEWS_KEPT:
            self.seen_at |= other.seen_at
        self.first_seen = min(self.first_seen, other.first_seen)
        self.last_seen = max(self.last_seen, other.last_seen)
        if other.best_region_px > self.best_region_px:
            self.best_region_px, self.crop_jpeg = other.best_region_px, other.crop_jpeg
        if other.best_score is not None:
            self.note_match(other.best_name, other.best_score)


# ---------------------------------------------------------------- signage map


@dataclass
class SignageEntry:
    """A recognised landmark grounded in the world (paper: tau with its region in M)."""

    name: str
    centroid: tuple[float, float, float]
    score: float
    observations: int
    instance_id: int
    first_recognised_t: float
    region: tuple[tuple[float, float], ...] | None = None  # nearest occupied contour, where a map exists


@dataclass
class SignageMap:
    """The signage map M: one entry per recognised landmark name."""

    entries: dict[str, SignageEntry] = field(default_factory=dict)

    def update(self, name: str, instance: TextInstance, score: float, t: float) -> bool:
        """Ground ``name`` at ``instance``; True when the name is new to the map."""
        prev = self.entries.get(name)
        if prev is not None and prev.score >= score and prev.instance_id != instance.id:
            return False
        first = prev.first_recognised_t if prev is not None else t
        self.entries[name] = SignageEntry(
            name,
            tuple(float(v) for v in instance.centroid),
            float(score),
            instance.n,
            instance.id,
            first,
            prev.region if prev else None,
        )
        return prev is None

    def ground_regions(self, grid, max_distance_m: float = 5.0) -> None:
        """Give each landmark its region: the nearest cluster of occupied map cells (its shopfront)."""
        import cv2

        from .mapping import OCCUPIED

        window = grid.known_window()
        sub = grid.crop(window)
        occ = (sub.state() == OCCUPIED).astype(np.uint8)
        n, labels = cv2.connectedComponents(cv2.dilate(occ, np.ones((3, 3), np.uint8)), connectivity=8)
        if n <= 1:
            return
        reach = int(max_distance_m / sub.resolution)
        for entry in self.entries.values():
            r, c = sub.to_cell(np.array(entry.centroid[:2]))[0]
            r0, r1 = max(0, r - reach), min(labels.shape[0], r + reach + 1)
            c0, c1 = max(0, c - reach), min(labels.shape[1], c + reach + 1)
            ys, xs = np.nonzero(labels[r0:r1, c0:c1])
            if not len(ys):
                continue
            k = int(np.argmin((ys + r0 - r) ** 2 + (xs + c0 - c) ** 2))
            label = labels[ys[k] + r0, xs[k] + c0]
            # the part of that cluster near the sign: a shopfront, not the whole mall's outline
            near = (labels[r0:r1, c0:c1] == label).astype(np.uint8)
            contours, _ = cv2.findContours(near, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
            hull = cv2.convexHull(np.vstack(contours)).reshape(-1, 2)
            cells = np.stack([hull[:, 1] + r0, hull[:, 0] + c0], axis=1)
            entry.region = tuple((float(x), float(y)) for x, y in sub.to_world(cells))

    def draw(self, grid, out: str | Path) -> Path:
        """The signage map: occupancy grid, each landmark's region, centroid and name."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Polygon as PolygonPatch

        from .fonts import matplotlib_cjk_family
        from .mapping import FREE, OCCUPIED

        family = matplotlib_cjk_family()
        sub = grid.crop(grid.known_window())
        state = sub.state()
        img = np.full(state.shape + (3,), 0.75)
        img[state == FREE] = 1.0
        img[state == OCCUPIED] = 0.15
        x0, y0 = sub.origin
        extent = (x0, x0 + state.shape[1] * sub.resolution, y0, y0 + state.shape[0] * sub.resolution)
        fig, ax = plt.subplots(figsize=(11, 11 * state.shape[0] / max(state.shape[1], 1) + 0.5), dpi=110)
        ax.imshow(img, origin="lower", extent=extent)
        for e in self.entries.values():
            if e.region:
                ax.add_patch(PolygonPatch(e.region, closed=True, fc="#ff7f0e55", ec="#ff7f0e", lw=1.5))
            ax.plot(e.centroid[0], e.centroid[1], "*", color="#2ca02c", ms=12)
            ax.annotate(
                f"{e.name} ({e.score:.2f}, {e.observations} obs)",
                e.centroid[:2],
                xytext=(6, 6),
                textcoords="offset points",
                fontsize=9,
                **({"fontfamily": family} if family else {}),
            )
        ax.set_title(f"signage map: {len(self.entries)} recognised landmarks (simulated run)", fontsize=10)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        fig.tight_layout()
        out = Path(out)
        fig.savefig(out)
        plt.close(fig)
        return out

    def to_json(self) -> dict:
        return {"landmarks": [e.__dict__ for e in self.entries.values()]}

    def write_json(self, path: str | Path) -> None:
        Path(path).write_text(
            json.dumps(self.to_json(), ensure_ascii=False, indent=2, default=_jsonable), encoding="utf-8"
        )


def _jsonable(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    raise TypeError(type(v))


def normalise_reading(text: str) -> str:
    """A reading as readings are compared: NFKC, accents dropped, case folded, without spaces."""
    text = unicodedata.normalize("NFKC", text)
    return (
        "".join(ch for ch in unicodedata.normalize("NFKD", text) if not unicodedata.combining(ch))
        .casefold()
        .replace(" ", "")
    )


def fold_name(name: str) -> str:
    """A shop name as names are told apart: without spaces, case folded ("Circle K" = "circlek")."""
    return "".join(name.split()).casefold()


def top_k(scores: dict[str, float], k: int) -> list[Match]:
    return [Match(n, s) for n, s in sorted(scores.items(), key=lambda kv: -kv[1])[:k]]


def restrict(names: Sequence[str], candidates: Collection[str] | None) -> list[str]:
    return list(names) if candidates is None else [n for n in names if n in candidates]
