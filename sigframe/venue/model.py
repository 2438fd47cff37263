"""Venue maps: the landmark names a robot is given and where the map draws them.

Paper Sec. III/IV-A: the venue map M portrays the landmarks; only their names
and map positions are used (no metric geometry is assumed), so a venue map here
is a set of named points in the map's own frame plus what is needed to draw it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from ..errors import VenueMapError

Frame = Literal["image", "metric"]
JSON_FORMAT = "sigframe.venue/1"

Point = tuple[float, float]


@dataclass(frozen=True)
class Landmark:
    """A named landmark (shop) on a venue map.

    ``position`` is in the map frame: pixels with y down for ``frame="image"``,
    metres with y north for ``frame="metric"``.
    """

    id: str
    name: str
    position: Point
    label_box: tuple[float, float, float, float] | None = None  # x0, y0, x1, y1 of the name
    footprint: tuple[Point, ...] | None = None  # outline polygon, where the source has one
    score: float | None = None  # OCR confidence, where the name was read from an image


@dataclass(frozen=True)
class VenueMap:
    """The landmarks of one venue map, in the map's frame."""

    landmarks: tuple[Landmark, ...]
    frame: Frame
    source: str
    image: str | None = None  # background image the positions refer to
    image_size: tuple[int, int] | None = None  # (width, height) in pixels
    outlines: tuple[tuple[Point, ...], ...] = ()  # non-landmark walkable outlines, for drawing
    attribution: str | None = None
    meta: dict[str, Any] = field(default_factory=dict, compare=False)

    def __post_init__(self) -> None:
        if not self.landmarks:
            raise VenueMapError(f"{self.source}: venue map has no landmarks")
        ids = [lm.id for lm in self.landmarks]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise VenueMapError(f"{self.source}: duplicate landmark ids: {', '.join(dup)}")
        for lm in self.landmarks:
            if not all(math.isfinite(c) for c in lm.position):
                raise VenueMapError(f"{self.source}: landmark {lm.id!r} has a non-finite position")

    @property
    def names(self) -> list[str]:
        """Distinct landmark names, in map order (the candidate set of recognition)."""
        return list(dict.fromkeys(lm.name for lm in self.landmarks))

    def landmark(self, key: str) -> Landmark:
        """The landmark with id ``key``, else the one named ``key`` (error if ambiguous)."""
        for lm in self.landmarks:
            if lm.id == key:
                return lm
        named = [lm for lm in self.landmarks if lm.name == key]
        if len(named) == 1:
            return named[0]
        if named:
            ids = ", ".join(lm.id for lm in named)
            raise VenueMapError(f"{self.source}: {len(named)} landmarks are named {key!r} ({ids}); use an id")
        raise VenueMapError(f"{self.source}: no landmark {key!r}; landmarks: {', '.join(self.names)}")

    # ---------------------------------------------------------------- JSON

    def to_json_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "format": JSON_FORMAT,
            "source": self.source,
            "frame": self.frame,
            "units": "px" if self.frame == "image" else "m",
        }
        if self.image is not None:
            out["image"] = self.image
        if self.image_size is not None:
            out["image_size"] = list(self.image_size)
        if self.attribution:
            out["attribution"] = self.attribution
        out["landmarks"] = [_landmark_json(lm) for lm in self.landmarks]
        if self.outlines:
            out["outlines"] = [[_r(p) for p in poly] for poly in self.outlines]
        if self.meta:
            out["meta"] = self.meta
        return out

    def write_json(self, path: str | Path, extra: dict[str, Any] | None = None) -> None:
        data = self.to_json_dict()
        if extra:
            data.update(extra)
        Path(path).write_text(json.dumps(data, ensure_ascii=False, indent=2) + "\n", encoding="utf-8")

    @classmethod
    def from_json_dict(cls, data: Any, source: str) -> VenueMap:
        try:
            doc = _VenueDoc.model_validate(data)
        except ValidationError as err:
            first = err.errors()[0]
            loc = ".".join(str(p) for p in first["loc"]) or "<root>"
            more = f" (and {err.error_count() - 1} more)" if err.error_count() > 1 else ""
            raise VenueMapError(f"{source}: {loc}: {first['msg']}{more}") from None
        landmarks = []
        for i, lm in enumerate(doc.landmarks):
            landmarks.append(
                Landmark(
                    id=lm.id or f"L{i:03d}",
                    name=lm.name,
                    position=(lm.x, lm.y),
                    label_box=tuple(lm.label_box) if lm.label_box else None,
                    footprint=tuple(tuple(p) for p in lm.footprint) if lm.footprint else None,
                    score=lm.score,
                )
            )
        return cls(
            landmarks=tuple(landmarks),
            frame=doc.frame,
            source=doc.source or source,
            image=doc.image,
            image_size=tuple(doc.image_size) if doc.image_size else None,
            outlines=tuple(tuple(tuple(p) for p in poly) for poly in doc.outlines),
            attribution=doc.attribution,
            meta=doc.meta,
        )

    @classmethod
    def read_json(cls, path: str | Path) -> VenueMap:
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise VenueMapError(f"{path}: no such venue file") from None
        except (OSError, UnicodeDecodeError) as err:
            raise VenueMapError(f"{path}: cannot read venue file: {err}") from None
        except json.JSONDecodeError as err:
            raise VenueMapError(f"{path}:{err.lineno}: malformed JSON: {err.msg}") from None
        venue = cls.from_json_dict(data, str(path))
        if venue.image and not Path(venue.image).is_absolute():
            # keep the background image findable relative to the JSON file
            candidate = (path.parent / venue.image).resolve()
            if candidate.exists():
                venue = replace(venue, image=str(candidate))
        return venue


def _r(p: Point) -> list[float]:
    return [round(float(p[0]), 3), round(float(p[1]), 3)]


def _landmark_json(lm: Landmark) -> dict[str, Any]:
    out: dict[str, Any] = {"id": lm.id, "name": lm.name, "x": round(lm.position[0], 3), "y": round(lm.position[1], 3)}
    if lm.label_box is not None:
        out["label_box"] = [round(v, 1) for v in lm.label_box]
    if lm.score is not None:
        out["score"] = round(lm.score, 4)
    if lm.footprint is not None:
        out["footprint"] = [_r(p) for p in lm.footprint]
    return out


class _LandmarkDoc(BaseModel):
    model_config = ConfigDict(extra="ignore")

    id: str | None = None
    name: str = Field(min_length=1)
    x: float = Field(allow_inf_nan=False)
    y: float = Field(allow_inf_nan=False)
    label_box: list[float] | None = Field(None, min_length=4, max_length=4)
    footprint: list[list[float]] | None = None
    score: float | None = None

    @field_validator("name")
    @classmethod
    def _strip(cls, v: str) -> str:
        v = " ".join(v.split())
        if not v:
            raise ValueError("name is blank")
        return v


class _VenueDoc(BaseModel):
    model_config = ConfigDict(extra="ignore")  # derived sections (topology) are ignored on read

    format: str | None = None
    source: str | None = None
    frame: Frame = "image"
    image: str | None = None
    image_size: list[int] | None = Field(None, min_length=2, max_length=2)
    attribution: str | None = None
    landmarks: list[_LandmarkDoc] = Field(min_length=1)
    outlines: list[list[list[float]]] = Field(default_factory=list)
    meta: dict[str, Any] = Field(default_factory=dict)

    @field_validator("format")
    @classmethod
    def _known_format(cls, v: str | None) -> str | None:
        if v is not None and v != JSON_FORMAT:
            raise ValueError(f"unsupported format {v!r}; expected {JSON_FORMAT!r}")
        return v
