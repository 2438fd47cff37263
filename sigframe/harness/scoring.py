"""Scoring an episode against ground truth (paper V-C metrics); the only place an episode's truth is read.

:class:`EpisodeScorer` observes an episode through the episode hooks and, when
the environment has a :class:`~sigframe.truth.TruthProvider`, adds the metrics
that need truth: ``signs_total`` (venue-map landmarks that are in the world),
``signs_recognized`` (distinct landmarks the agent ends holding at their own
sign: the nearest shop sign within 10 m of the fused instance shows that name;
every grounding is judged, the first and each later move of a name to another
sign, and a name counts by its last one), ``false_recognitions`` (distinct
names grounded wrongly at some time) split into
``false_off_map`` (signs of shops the venue map does not show, or no shop
sign) and ``false_confusions`` (another landmark's sign), ``coverage``, ``time_per_sign_s``,
``explored_fraction``, and the true ``path_length_m``. Without truth those
keys are None and the agent's own metrics stand.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..hookspecs import hookimpl
from ..truth import TruthProvider, WorldTruth
from .oracle import explored_fraction

log = logging.getLogger(__name__)

SIGN_RADIUS_M = 10.0  # a recognised instance belongs to the nearest shop sign this close (depth noise of far views)
TRUTH_METRICS = (
    "signs_total",
    "signs_recognized",
    "false_recognitions",
    "false_off_map",
    "false_confusions",
    "coverage",
    "time_per_sign_s",
    "recognized",
    "wrong",
    "first_recognition_s",
    "explored_fraction",
)


@dataclass(frozen=True)
class Verdict:
    """How the scorer judged one recognition.

    ``kind``: ``right`` (the sign it belongs to is that landmark's), ``off_map``
    (a shop the venue map does not show, or no shop sign within
    ``SIGN_RADIUS_M``: a promotion, a corridor sign), ``confusion`` (another
    landmark's sign). ``owner``: the shop name of the sign it belongs to.
    """

    kind: str
    owner: str | None
    distance_m: float | None

    @property
    def right(self) -> bool:
        return self.kind == "right"


def judge_recognition(truth: WorldTruth, name: str, centroid, on_map: set[str] | None = None) -> Verdict:
    """Which shop's sign a recognised instance belongs to: the nearest shop-name sign within 10 m of it.

    Right when that sign shows ``name``. The radius covers depth noise of far
    views (D455: 1 m at 14 m); the nearest sign wins, so a landmark's name read
    off the neighbouring shop's sign is wrong. ``on_map``: the venue map's names
    (to tell confusions between landmarks from shops off the map)."""
    signs = truth.landmark_signs
    best = min(signs, key=lambda s: math.dist(s.centre[:2], centroid[:2]), default=None)
    distance = math.dist(best.centre[:2], centroid[:2]) if best is not None else None
    if best is None or distance > SIGN_RADIUS_M:
        return Verdict("off_map", None, distance)
    if best.text == name:
        return Verdict("right", best.text, distance)
    return Verdict("confusion" if on_map is not None and best.text in on_map else "off_map", best.text, distance)


def recognition_is_right(truth: WorldTruth, name: str, centroid) -> bool:
    """Whether a recognition of ``name`` at ``centroid`` is of that shop's sign (see :func:`judge_recognition`)."""
    return judge_recognition(truth, name, centroid).right


class EpisodeScorer:
    """Observes an episode and scores it against its environment's ground truth (if any)."""

    def __init__(self) -> None:
        self.truth: TruthProvider | None = None
        self.true_trajectory: list[tuple[float, float, float, float]] = []  # t, x, y, yaw
        self.verdicts: list[tuple[Any, Verdict]] = []  # (Recognition, how it was judged) in order

    @hookimpl
    def sigframe_episode_start(self, episode) -> None:
        self.truth = episode.truth

    @hookimpl
    def sigframe_episode_step(self, episode, step) -> None:
        if self.truth is None:
            return
        true = self.truth.true_pose()
        self.true_trajectory.append((step.t, true.x, true.y, true.yaw))
        world = self.truth.truth()
        on_map = set(episode.agent.venue.names)
        for r in step.recognitions:
            verdict = judge_recognition(world, r.name, r.centroid, on_map)
            self.verdicts.append((r, verdict))
            if not verdict.right:
                log.info(
                    "t=%.1f %s (%.2f) is a false recognition: %s sign of %s",
                    r.t,
                    r.name,
                    r.score,
                    verdict.kind,
                    verdict.owner,
                )

    def is_right(self, recognition) -> bool | None:
        return next((v.right for r, v in self.verdicts if r is recognition), None)

    def _found_since(self, held: set[str]) -> dict[str, float]:
        """The names whose last grounding was at their own sign and that the agent still holds, each with the
        time of its first right grounding after its last wrong one."""
        since: dict[str, float | None] = {}
        for r, v in self.verdicts:
            if not v.right:
                since[r.name] = None
            elif since.get(r.name) is None:
                since[r.name] = r.t
        return {name: t for name, t in since.items() if t is not None and name in held}

    @hookimpl
    def sigframe_episode_metrics(self, episode, metrics: dict[str, Any]) -> dict[str, Any]:
        if self.truth is None:
            return dict.fromkeys(TRUTH_METRICS)
        world = self.truth.truth()
        names_on_map = set(episode.agent.venue.names)
        total = len({s.name for s in world.shops} & names_on_map)
        held = set(episode.agent.signage.entries)  # a name the alignment dropped for good is not claimed
        found_since = self._found_since(held)
        correct = sorted(found_since)
        wrong = sorted({r.name for r, v in self.verdicts if not v.right})
        t = metrics["sim_time_s"]
        xy = np.array([(x, y) for _, x, y, _ in self.true_trajectory]).reshape(-1, 2)
        return {
            "signs_total": total,
            "signs_recognized": len(correct),
            "false_recognitions": len(wrong),
            "false_off_map": sum(v.kind == "off_map" for _, v in self.verdicts),
            "false_confusions": sum(v.kind == "confusion" for _, v in self.verdicts),
            "coverage": len(correct) / total if total else 0.0,
            "time_per_sign_s": t / len(correct) if correct else None,
            "path_length_m": round(float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))), 2)
            if len(xy) > 1
            else 0.0,
            "explored_fraction": round(explored_fraction(world, episode.agent.grid), 3),
            "recognized": correct,
            "wrong": wrong,
            "first_recognition_s": {name: round(t, 2) for name, t in found_since.items()},
            "false_recognition_log": [
                {
                    "t": round(r.t, 2),
                    "name": r.name,
                    "score": round(r.score, 3),
                    "kind": v.kind,
                    "sign_of": v.owner,
                    "distance_m": None if v.distance_m is None else round(v.distance_m, 2),
                }
                for r, v in self.verdicts
                if not v.right
            ],
        }
