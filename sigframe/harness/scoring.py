"""Scoring an episode against ground truth (paper V-C metrics); the only place an episode's truth is read.

:class:`EpisodeScorer` observes an episode through the episode hooks and, when
the environment has a :class:`~sigframe.truth.TruthProvider`, adds the metrics
that need truth: ``signs_total`` (venue-map landmarks that are in the world),
``signs_recognized`` (distinct landmarks recognised with the right name near
their sign), ``false_recognitions``, ``coverage``, ``time_per_sign_s``,
``explored_fraction``, and the true ``path_length_m``. Without truth those
keys are None and the agent's own metrics stand.
"""

from __future__ import annotations

import logging
import math
from typing import Any

import numpy as np

from ..hookspecs import hookimpl
from ..truth import TruthProvider, WorldTruth
from .oracle import explored_fraction

log = logging.getLogger(__name__)

RIGHT_SIGN_RADIUS_M = 10.0  # a recognition counts when a sign of that name is this close (depth noise of far views)
TRUTH_METRICS = (
    "signs_total",
    "signs_recognized",
    "false_recognitions",
    "coverage",
    "time_per_sign_s",
    "recognized",
    "wrong",
    "first_recognition_s",
    "explored_fraction",
)


def recognition_is_right(truth: WorldTruth, name: str, centroid) -> bool:
    """Is a sign of a shop called ``name`` within 10 m of where it was recognised?

    The tolerance covers depth noise of far views (D455: 1 m at 14 m); it
    still catches a right name read off another shop's sign."""
    return any(
        sign.text == name and math.dist(sign.centre[:2], centroid[:2]) < RIGHT_SIGN_RADIUS_M
        for sign in truth.landmark_signs
    )


class EpisodeScorer:
    """Observes an episode and scores it against its environment's ground truth (if any)."""

    def __init__(self) -> None:
        self.truth: TruthProvider | None = None
        self.true_trajectory: list[tuple[float, float, float, float]] = []  # t, x, y, yaw
        self.verdicts: list[tuple[Any, bool]] = []  # (Recognition, right?) in order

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
        for r in step.recognitions:
            right = recognition_is_right(world, r.name, r.centroid)
            self.verdicts.append((r, right))
            if not right:
                log.info("t=%.1f %s (%.2f) is a false recognition", r.t, r.name, r.score)

    def is_right(self, recognition) -> bool | None:
        return next((ok for r, ok in self.verdicts if r is recognition), None)

    @hookimpl
    def sigframe_episode_metrics(self, episode, metrics: dict[str, Any]) -> dict[str, Any]:
        if self.truth is None:
            return dict.fromkeys(TRUTH_METRICS)
        world = self.truth.truth()
        names_on_map = set(episode.agent.venue.names)
        total = len({s.name for s in world.shops} & names_on_map)
        correct = sorted({r.name for r, ok in self.verdicts if ok})
        wrong = sorted({r.name for r, ok in self.verdicts if not ok})
        t = metrics["sim_time_s"]
        xy = np.array([(x, y) for _, x, y, _ in self.true_trajectory]).reshape(-1, 2)
        return {
            "signs_total": total,
            "signs_recognized": len(correct),
            "false_recognitions": len(wrong),
            "coverage": len(correct) / total if total else 0.0,
            "time_per_sign_s": t / len(correct) if correct else None,
            "path_length_m": round(float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))), 2)
            if len(xy) > 1
            else 0.0,
            "explored_fraction": round(explored_fraction(world, episode.agent.grid), 3),
            "recognized": correct,
            "wrong": wrong,
            "first_recognition_s": {r.name: round(r.t, 2) for r, ok in self.verdicts if ok},
        }
