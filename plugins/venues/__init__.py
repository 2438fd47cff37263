"""Venue-map readers (paper Sec. III and IV-A): image (PP-OCR + pins), JSON, OSM indoor GeoJSON."""

from __future__ import annotations

from pathlib import Path
from typing import ClassVar, Literal

from pydantic import Field, field_validator

from sigframe import hookimpl
from sigframe.components import VenueReader
from sigframe.registry import Params
from sigframe.venue.image_map import DEFAULT_EXCLUDE, ImageMapOptions, parse_venue_image
from sigframe.venue.model import VenueMap
from sigframe.venue.osm import (
    DEFAULT_LANDMARK_KEYS,
    DEFAULT_LANDMARK_ROOMS,
    read_indoor_level,
    venue_from_indoor_level,
)


class ImageVenueReader(VenueReader):
    """Venue map from an image: names by PP-OCRv6, positions at their map pins (paper IV-A).

    The paper reads names off Google-My-Maps screenshots with an OCR model
    (CnOCR); here PP-OCRv6 from the rapidocr wheel. Each name is assigned to the
    pin beside it and placed at the pin's tip; without pins, at the label centre.
    Text that is no landmark name (map UI, numbers, labels far from any pin) is
    dropped and logged.
    """

    name: ClassVar[str] = "image"

    class Params(Params):
        path: Path = Field(description="venue-map image (PNG, JPEG, ...)")
        min_score: float = Field(0.6, ge=0, le=1, description="minimum OCR confidence of a name")
        pins: bool = Field(True, description="look for map pins and place names at their tips")
        max_label_distance: float = Field(3.0, gt=0, le=50, description="largest label-to-pin gap, in text heights")
        keep_unpinned: bool = Field(False, description="keep names with no pin, at the label centre")
        exclude: list[str] = Field(list(DEFAULT_EXCLUDE), description="text that is never a name")
        det_limit_side_len: int = Field(1600, ge=320, le=8192, description="PP-OCR detector input size")
        det_limit_type: Literal["min", "max"] = Field(
            "min", description="min: upscale the short side to det_limit_side_len (accurate on maps)"
        )

    def read(self) -> VenueMap:
        p = self.params
        opts = ImageMapOptions(
            min_score=p.min_score,
            pins=p.pins,
            max_label_distance=p.max_label_distance,
            keep_unpinned=p.keep_unpinned,
            exclude=tuple(p.exclude),
            det_limit_side_len=p.det_limit_side_len,
            det_limit_type=p.det_limit_type,
        )
        return parse_venue_image(p.path, opts)


class JsonVenueReader(VenueReader):
    """Venue map from a ``sigframe.venue/1`` JSON file of landmark names and positions."""

    name: ClassVar[str] = "json"

    class Params(Params):
        path: Path = Field(description="venue JSON (as written by `sigframe venue parse`)")

    def read(self) -> VenueMap:
        return VenueMap.read_json(self.params.path)


class OsmIndoorVenueReader(VenueReader):
    """Venue map from an OpenStreetMap indoor GeoJSON: named shop rooms of one level.

    Rooms are projected to a local metric frame (metres, x east, y north) and
    placed at their centroids. The paper's maps are non-metric; this one is
    metric, and a distorted version is what the simulator hands the robot.
    """

    name: ClassVar[str] = "osm-indoor"

    class Params(Params):
        path: Path = Field(description="OSM indoor GeoJSON (Simple Indoor Tagging)")
        level: str = Field("0", description="OSM level to read, e.g. '0', '1', '-1'")
        landmark_keys: list[str] = Field(
            list(DEFAULT_LANDMARK_KEYS), description="a named room with any of these tags is a landmark"
        )
        landmark_rooms: list[str] = Field(
            list(DEFAULT_LANDMARK_ROOMS), description="room=* values that make a named room a landmark"
        )
        min_area_m2: float = Field(0.5, ge=0, le=10_000, description="rooms smaller than this are skipped")

        @field_validator("level", mode="before")
        @classmethod
        def _level_as_text(cls, v):  # YAML reads `level: 0` as an int
            return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    def read(self) -> VenueMap:
        p = self.params
        level = read_indoor_level(p.path, p.level, min_area_m2=p.min_area_m2)
        return venue_from_indoor_level(level, p.landmark_keys, p.landmark_rooms)


@hookimpl
def sigframe_register_components(registry) -> None:
    for cls in (ImageVenueReader, JsonVenueReader, OsmIndoorVenueReader):
        registry.add(cls)
