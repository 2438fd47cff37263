"""OpenStreetMap indoor maps (Simple Indoor Tagging) as venue maps and floor plans.

A GeoJSON FeatureCollection of ``indoor=room|area|corridor|wall`` features with
``level`` tags is cut to one level and projected to a local metric frame
(azimuthal equidistant about the level's centre: x east, y north, metres).
Named shop-like rooms become landmarks at their centroids; corridors and areas
are kept as the walkable outline. The simulator builds worlds from the same
:class:`IndoorLevel`.
"""

from __future__ import annotations

import json
import logging
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyproj
import shapely
from shapely.geometry import MultiPolygon, Polygon, shape

from ..errors import VenueMapError
from .model import Landmark, VenueMap

log = logging.getLogger(__name__)

OSM_ATTRIBUTION = "Map data (c) OpenStreetMap contributors, ODbL"
_LEVEL_TOKEN = re.compile(r"^\s*(-?\d+(?:\.\d+)?)\s*(?:-\s*(-?\d+(?:\.\d+)?))?\s*$")

DEFAULT_LANDMARK_KEYS = ("shop", "amenity", "craft", "office", "leisure", "tourism")
DEFAULT_LANDMARK_ROOMS = ("shop", "restaurant", "cafe", "bar", "fast_food", "office")


def parse_levels(value: Any) -> set[float]:
    """The levels an OSM ``level`` tag covers: ``"0"``, ``"0;1"``, ``"-1-2"`` (a range)."""
    if value is None:
        return set()
    levels: set[float] = set()
    for token in str(value).split(";"):
        m = _LEVEL_TOKEN.match(token)
        if not m:
            continue
        lo = float(m.group(1))
        hi = float(m.group(2)) if m.group(2) is not None else lo
        lo, hi = min(lo, hi), max(lo, hi)
        levels.add(lo)
        k = math.floor(lo) + 1
        while k < hi:
            levels.add(float(k))
            k += 1
        levels.add(hi)
    return levels


def _level_key(level: str | float) -> float:
    try:
        return float(level)
    except (TypeError, ValueError):
        raise VenueMapError(f"level {level!r} is not a number (OSM levels are like 0, 1, -1, 0.5)") from None


def _fmt_level(level: float) -> str:
    return str(int(level)) if float(level).is_integer() else str(level)


@dataclass(frozen=True)
class IndoorFeature:
    """One indoor polygon of a level, in the local metric frame."""

    osm_id: str
    indoor: str  # room | area | corridor | wall | ...
    geometry: Polygon | MultiPolygon
    tags: dict[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str | None:
        name = self.tags.get("name")
        return " ".join(str(name).split()) if name else None


@dataclass(frozen=True)
class IndoorLevel:
    """One level of an OSM indoor map, projected to metres about ``origin_lonlat``."""

    source: str
    level: float
    origin_lonlat: tuple[float, float]
    features: tuple[IndoorFeature, ...]

    @property
    def rooms(self) -> list[IndoorFeature]:
        return [f for f in self.features if f.indoor == "room"]

    @property
    def walkable(self) -> list[IndoorFeature]:
        return [f for f in self.features if f.indoor in ("corridor", "area")]

    def shops(
        self,
        keys: Iterable[str] = DEFAULT_LANDMARK_KEYS,
        room_values: Iterable[str] = DEFAULT_LANDMARK_ROOMS,
    ) -> list[IndoorFeature]:
        """Named rooms tagged as a shop, restaurant or similar: the venue's landmarks."""
        keys, room_values = tuple(keys), tuple(room_values)
        return [
            f
            for f in self.features
            if f.indoor in ("room", "area")
            and f.name
            and (any(f.tags.get(k) for k in keys) or f.tags.get("room") in room_values)
        ]


def load_geojson(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise VenueMapError(f"{path}: no such GeoJSON file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise VenueMapError(f"{path}: cannot read GeoJSON: {err}") from None
    except json.JSONDecodeError as err:
        raise VenueMapError(f"{path}:{err.lineno}: malformed JSON: {err.msg}") from None
    if not isinstance(data, dict) or data.get("type") != "FeatureCollection":
        raise VenueMapError(f"{path}: not a GeoJSON FeatureCollection")
    if not isinstance(data.get("features"), list):
        raise VenueMapError(f"{path}: FeatureCollection has no 'features' list")
    return data


def _indoor_polygons(data: dict[str, Any], source: str):
    for i, feat in enumerate(data["features"]):
        if not isinstance(feat, dict):
            continue
        props = feat.get("properties") or {}
        geom = feat.get("geometry") or {}
        if not props.get("indoor") or geom.get("type") not in ("Polygon", "MultiPolygon"):
            continue
        try:
            g = shape(geom)
        except Exception as err:  # shapely raises several types on bad coords
            log.warning("%s: feature %d: unreadable geometry skipped: %s", source, i, err)
            continue
        yield str(feat.get("id") or props.get("id") or f"feature/{i}"), props, g


def available_levels(path: str | Path) -> list[float]:
    """Every level that has at least one indoor polygon."""
    data = load_geojson(path)
    levels: set[float] = set()
    for _, props, _ in _indoor_polygons(data, str(path)):
        levels |= parse_levels(props.get("level"))
    return sorted(levels)


def read_indoor_level(path: str | Path, level: str | float, min_area_m2: float = 0.5) -> IndoorLevel:
    """Cut ``level`` out of an OSM indoor GeoJSON and project it to metres."""
    source = str(path)
    data = load_geojson(path)
    want = _level_key(level)
    picked = []
    all_levels: set[float] = set()
    for osm_id, props, geom in _indoor_polygons(data, source):
        levels = parse_levels(props.get("level"))
        all_levels |= levels
        if want in levels:
            picked.append((osm_id, props, geom))
    if not all_levels:
        raise VenueMapError(f"{source}: no indoor polygons with a level tag (not an OSM indoor map?)")
    if not picked:
        have = ", ".join(_fmt_level(v) for v in sorted(all_levels))
        raise VenueMapError(f"{source}: level {_fmt_level(want)} does not exist; levels: {have}")
    minx, miny, maxx, maxy = shapely.total_bounds([g for _, _, g in picked])
    lon0, lat0 = (minx + maxx) / 2.0, (miny + maxy) / 2.0
    proj = pyproj.Transformer.from_crs(
        "EPSG:4326",
        f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +datum=WGS84 +units=m",
        always_xy=True,
    )
    features = []
    for osm_id, props, geom in picked:
        g = shapely.transform(geom, lambda xy: np.column_stack(proj.transform(xy[:, 0], xy[:, 1])))
        if not g.is_valid:
            g = shapely.make_valid(g)
            polys = [p for p in getattr(g, "geoms", [g]) if isinstance(p, (Polygon, MultiPolygon))]
            if not polys:
                log.warning("%s: %s: degenerate polygon skipped", source, osm_id)
                continue
            g = shapely.union_all(polys)
        if g.area < min_area_m2:
            log.warning("%s: %s: polygon of %.2f m2 < %.2f m2 skipped", source, osm_id, g.area, min_area_m2)
            continue
        features.append(IndoorFeature(osm_id, str(props.get("indoor")), g, dict(props)))
    return IndoorLevel(source, want, (lon0, lat0), tuple(features))


def _largest_polygon(g: Polygon | MultiPolygon) -> Polygon:
    return max(getattr(g, "geoms", [g]), key=lambda p: p.area)


def venue_from_indoor_level(
    level: IndoorLevel,
    keys: Iterable[str] = DEFAULT_LANDMARK_KEYS,
    room_values: Iterable[str] = DEFAULT_LANDMARK_ROOMS,
) -> VenueMap:
    """Landmarks = named shop rooms at their centroids (``representative_point`` if outside)."""
    shops = level.shops(keys, room_values)
    if not shops:
        named = sum(1 for f in level.rooms if f.name)
        raise VenueMapError(
            f"{level.source}: level {_fmt_level(level.level)} has no named shop rooms "
            f"({len(level.rooms)} rooms, {named} named; landmark tags: {', '.join(keys)})"
        )
    landmarks = []
    for f in shops:
        c = f.geometry.centroid
        if not f.geometry.contains(c):  # L-shaped rooms: keep the point inside
            c = f.geometry.representative_point()
        outline = _largest_polygon(f.geometry).exterior.coords
        landmarks.append(
            Landmark(
                id=f.osm_id,
                name=f.name or "",
                position=(round(c.x, 3), round(c.y, 3)),
                footprint=tuple((round(x, 3), round(y, 3)) for x, y in outline),
            )
        )
    outlines = tuple(
        tuple((round(x, 3), round(y, 3)) for x, y in _largest_polygon(f.geometry).exterior.coords)
        for f in level.walkable
    )
    return VenueMap(
        landmarks=tuple(landmarks),
        frame="metric",
        source=level.source,
        outlines=outlines,
        attribution=OSM_ATTRIBUTION,
        meta={
            "reader": "osm-indoor",
            "level": _fmt_level(level.level),
            "origin_lonlat": list(level.origin_lonlat),
        },
    )
