"""Ground truth of a simulated (or annotated) world: for scoring only.

Nothing here may reach perception or planning; an environment that knows it
hands out a :class:`TruthProvider` through
:meth:`sigframe.components.Environment.ground_truth`, read by the harness
(scoring, oracle, figures) and by tools, never by the agent.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from .errors import InputError
from .types import Pose2D

Point = tuple[float, float]


@dataclass(frozen=True)
class SignTruth:
    """One text panel in the world: a landmark's sign, or distractor text."""

    id: str
    text: str
    shop_id: str | None  # None for distractors that belong to no shop
    is_landmark: bool  # True: shows the shop's name; False: promotions, hours, exits, ...
    centre: tuple[float, float, float]  # world, metres
    normal: Point  # unit vector on the floor plane, pointing to where it can be read from
    width: float
    height: float
    style: str  # the sign-style generator's description (font, material, layout)

    def viewing_pose(self, distance: float, angle_deg: float = 0.0, yaw_offset: float = 0.0) -> Pose2D:
        """A pose ``distance`` m away, ``angle_deg`` off the sign's normal, looking at it (tools, tests)."""
        x, y, _ = self.centre
        a = math.atan2(self.normal[1], self.normal[0]) + math.radians(angle_deg)
        px, py = x + distance * math.cos(a), y + distance * math.sin(a)
        return Pose2D(px, py, math.atan2(y - py, x - px) + yaw_offset)


@dataclass(frozen=True)
class ShopTruth:
    id: str
    name: str
    polygon: tuple[Point, ...]
    front: tuple[Point, Point]  # the shopfront segment on the walkable space
    sign_ids: tuple[str, ...]


@dataclass(frozen=True)
class WorldTruth:
    """Floor plan, shops and signs of a world, in the world frame (metres)."""

    name: str
    walkable: tuple[tuple[Point, ...], ...]  # exterior rings of walkable polygons
    holes: tuple[tuple[Point, ...], ...]  # interior rings (pillars, voids)
    walls: tuple[tuple[Point, Point], ...]
    shops: tuple[ShopTruth, ...]
    signs: tuple[SignTruth, ...]
    attribution: str | None = None

    def shop(self, shop_id: str) -> ShopTruth:
        return next(s for s in self.shops if s.id == shop_id)

    @property
    def landmark_signs(self) -> list[SignTruth]:
        return [s for s in self.signs if s.is_landmark]

    def landmark_signs_of(self, shop_id: str) -> list[SignTruth]:
        """The landmark signs of shop ``shop_id`` (a shop may show its name on more than one)."""
        sign_ids = self.shop(shop_id).sign_ids
        return [s for s in self.landmark_signs if s.id in sign_ids]


@runtime_checkable
class TruthProvider(Protocol):
    """What a simulator or an annotated log knows that the robot does not."""

    def truth(self) -> WorldTruth:
        """Floor plan, shops and signs in the world frame."""

    def true_pose(self) -> Pose2D:
        """The robot's true base pose now."""


def require_truth(env, what: str) -> TruthProvider:
    """``env``'s truth provider, or a clear error saying that ``what`` needs one."""
    provider = env.ground_truth()
    if provider is None:
        raise InputError(f"{what} needs an environment with ground truth; environment {env.name!r} has none")
    return provider


def truth_to_dict(truth: WorldTruth) -> dict:
    """A JSON-able copy of ``truth`` (the sidecar of a recorded bag)."""
    import dataclasses

    return dataclasses.asdict(truth)


def truth_from_dict(doc: dict, where: str = "truth") -> WorldTruth:
    """The inverse of :func:`truth_to_dict`; an InputError names a missing or malformed part."""

    def points(seq):
        return tuple(tuple(float(v) for v in p) for p in seq)

    try:
        shops = tuple(
            ShopTruth(s["id"], s["name"], points(s["polygon"]), points(s["front"]), tuple(s["sign_ids"]))
            for s in doc["shops"]
        )
        signs = tuple(
            SignTruth(
                s["id"],
                s["text"],
                s["shop_id"],
                bool(s["is_landmark"]),
                tuple(float(v) for v in s["centre"]),
                tuple(float(v) for v in s["normal"]),
                float(s["width"]),
                float(s["height"]),
                s.get("style", ""),
            )
            for s in doc["signs"]
        )
        return WorldTruth(
            doc.get("name", where),
            tuple(points(r) for r in doc.get("walkable", ())),
            tuple(points(r) for r in doc.get("holes", ())),
            tuple((tuple(a), tuple(b)) for a, b in doc.get("walls", ())),
            shops,
            signs,
            doc.get("attribution"),
        )
    except (KeyError, TypeError, ValueError) as err:
        raise InputError(f"{where}: not a world truth document ({type(err).__name__}: {err})") from None
