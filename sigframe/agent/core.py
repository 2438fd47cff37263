"""SignageAgent: Algorithm 1 of the paper, one step per observation."""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..alignment import Similarity2D, prediction_std, venue_to_right_handed
from ..rectify import spot_with_wall_views
from ..signage import SignageEntry, SignageMap, TextInstance, candidate_names
from ..types import Frontier, Goal, Observation, PathCommand, Pose2D, RobotSpec, TextRegion, VelocityCommand, Viewpoint
from .coverage import CameraCoverage
from .goals import GoalKeeper
from .viewpoints import facade_viewpoints, predicted_place_viewpoint, sign_viewpoints

if TYPE_CHECKING:
    from ..components import (
        Aligner,
        FrontierDetector,
        Fusion,
        Generator,
        Mapper,
        PathPlanner,
        Planner,
        Recognizer,
        RoutePlanner,
        Spotter,
    )
    from ..config import ControlSection, RunSection
    from ..venue.model import VenueMap

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Recognition:
    """A landmark the agent recognised: its name, score and where the sign is.

    The first for each name, then one each time a better-scoring view grounds the name at another text
    instance (``regrounded``): the signage map then places the landmark at that sign instead."""

    t: float
    name: str
    landmark_id: str
    score: float
    centroid: tuple[float, float, float]
    instance_id: int
    regrounded: bool = False


@dataclass
class AgentStep:
    """What the agent perceived and decided at one observation (handed to the episode hooks).

    ``frontiers`` and ``candidate_viewpoints`` are those of the latest
    replanning (``replanned``: at this step); ``stop`` is set on the last
    step, and ``command`` on every other one.
    """

    t: float
    obs: Observation
    regions: list[TextRegion] | None = None
    recognitions: list[Recognition] = field(default_factory=list)
    viewpoints: list[Viewpoint] = field(default_factory=list)
    subgoal: np.ndarray | None = None
    frontiers: list[Frontier] = field(default_factory=list)
    candidate_viewpoints: list[Viewpoint] = field(default_factory=list)
    replanned: bool = False
    goal: Goal | None = None
    path: list[tuple[float, float]] | None = None
    command: VelocityCommand | PathCommand | None = None
    stop: str | None = None


@dataclass(frozen=True)
class AgentParts:
    """The components the agent decides with, built from the config for the robot."""

    mapper: Mapper
    frontier_detector: FrontierDetector
    spotter: Spotter
    generator: Generator | None
    recognizer: Recognizer
    fusion: Fusion
    route_planner: RoutePlanner
    aligner: Aligner
    planner: Planner
    path_planner: PathPlanner


class SignageAgent:
    """Signage-aware exploration using a venue map (Algorithm 1): sensing in, commands out.

    :meth:`start` is the offline stage (the route over the venue map's
    landmarks, the recognizer's priors); each :meth:`step` maps (line 3),
    understands signage (lines 5-11: spot, fuse in 3D, recognise within
    NN(G, tau, h) of Eq. 1, ground in the signage map), aligns the venue map
    once two landmarks are found and back-projects the next one (g of Eq. 3),
    and chooses the next best pose and its path (lines 13-14, Eqs. 3-5). It
    stops when every landmark on the venue map is recognised, when nothing is
    left to explore, when stuck, or at ``run.max_sim_time_s``.
    """

    RESTORE_MIN_FOUND = 3  # a dropped landmark comes back when this many found ones agree with it (two always fit)

    def __init__(self, parts: AgentParts, run: RunSection, control: ControlSection, robot: RobotSpec) -> None:
        self.parts, self.run, self.control, self.robot = parts, run, control, robot
        self.goals = GoalKeeper(parts.planner, parts.frontier_detector, parts.path_planner, run, control, robot)
        self.signage = SignageMap()
        self.trajectory: list[tuple[float, float, float, float]] = []  # t, x, y, yaw as the robot estimates it
        self.recognitions: list[Recognition] = []
        self.perception_ms: list[float] = []
        self.found: dict[str, np.ndarray] = {}  # landmark id -> world xy of its sign
        self.last_id: str | None = None  # tau_{t-1} of Eq. 1
        self.alignment: Similarity2D | None = None
        self.subgoal: np.ndarray | None = None
        self.subgoals: list[tuple[float, str, float, float]] = []  # t, landmark id, x, y
        self.subgoal_std: float | None = None  # m, of where the alignment puts g
        self.next_id: str | None = None  # the route landmark g stands for
        # route landmarks passed over for now (see _subgoal): id -> None (passed by patience) or the predicted
        # place that was seen without its sign
        self._passed: dict[str, np.ndarray | None] = {}
        self._look_radius: dict[str, float] = {}  # m, a retired landmark's widened search (run.retired_widen)
        self.retired: list[tuple[float, str]] = []  # t, name of each landmark retired by a seen place
        # t, name of each landmark passed over by run.subgoal_budget_factor
        self.timed_out: list[tuple[float, str]] = []
        self._g_since: tuple[str, float, float] | None = None  # g's landmark, since when, how far it was then (m)
        self._spared: set[str] = set()  # landmarks whose time ran out on the way to look at their walls
        self.coverage = CameraCoverage(control.read_range_m, max_incidence_deg=control.read_max_incidence_deg)
        self._facades: tuple[float, list[Viewpoint]] = (-math.inf, [])  # when made, and the facade viewpoints
        self._search: tuple[float, str | None, np.ndarray | None] = (-math.inf, None, None)  # when, for whom, where
        self._rejected: set[tuple[str, int]] = set()  # (name, text instance) the alignment judged false
        self.dropped: list[tuple[float, str]] = []  # t, name of each landmark dropped that way
        self.restored: list[tuple[float, str]] = []  # t, name of each dropped landmark a later fit took back
        # dropped landmarks, still fitted each time: one a later alignment agrees with comes back (lid -> entry)
        self._suspects: dict[str, SignageEntry] = {}
        self._near_since: dict[str, float] = {}
        self._route_pick: tuple[frozenset[str], str | None] | None = None  # landmarks left, g (route_from robot)
        self._last_perception = -1e9

    @property
    def grid(self):
        return self.parts.mapper.grid

    def start(self, venue: VenueMap, seed: int = 0) -> None:
        """The offline stage: graph and route over the venue map (IV-A) and the recognizer's priors (IV-B)."""
        self.venue = venue
        self.route = self.parts.route_planner.plan(venue, seed=seed)
        self.parts.recognizer.prepare(venue.names, self.parts.spotter, self.parts.generator)
        positions = venue_to_right_handed([lm.position for lm in venue.landmarks], venue.frame)
        self.venue_xy = {lm.id: p for lm, p in zip(venue.landmarks, positions)}
        self.id_of_name: dict[str, str] = {}
        for lm in venue.landmarks:
            self.id_of_name.setdefault(lm.name, lm.id)
        # predicted-place viewpoints share the visited set with text instances (ids >= 0): negative ids
        self.place_viewpoint_id = {lm.id: -1 - k for k, lm in enumerate(venue.landmarks)}

    def step(self, obs: Observation) -> AgentStep:
        """Algorithm 1 on one observation: the command to execute, or why the search is over."""
        step = self.perceive(obs)
        step.stop = self._search_over(obs.t)
        if step.stop is None:  # lines 13-14
            step.stop = self.goals.update(
                self.grid,
                obs.pose,
                obs.t,
                bool(obs.meta.get("bumped")),
                step.viewpoints,
                self.subgoal,
                self.subgoal_std,
            )
            step.replanned = self.goals.replanned
        step.frontiers, step.candidate_viewpoints = self.goals.frontiers, self.goals.viewpoints
        step.goal, step.path = self.goals.goal, self.goals.path
        if step.stop is None:
            step.command = self.goals.command(obs.pose)
        return step

    def perceive(self, obs: Observation) -> AgentStep:
        """Algorithm 1's sensing half on one observation: map (line 3), understand signage (lines 5-11), align
        the venue map and place the next landmark (Eq. 3's g). No decision: a policy of one's own may act on it."""
        step = AgentStep(obs.t, obs)
        self.trajectory.append((obs.t, obs.pose.x, obs.pose.y, obs.pose.yaw))
        self.parts.mapper.integrate(obs)
        self._understand_signage(obs, step)
        step.viewpoints = self._viewpoints(obs.t)
        if len(self.anchors) >= 2:
            self._align(obs.pose, obs.t)
        step.subgoal = self.subgoal
        return step

    def all_landmarks_found(self) -> bool:
        """Every landmark recognised, each one anchoring the map (a tentative one may be another shop's)."""
        return set(self.id_of_name.values()) <= set(self.anchors)

    @property
    def anchors(self) -> dict[str, np.ndarray]:
        """The found landmarks that anchor the venue map (its alignment, the route's progress, the search's end):
        all of them, or with run.anchor_min_score those a view has scored that high. A weaker one is tentative:
        fitted only when the fit can judge it (enough landmarks agree), and dropped when it does not agree."""
        least = self.run.anchor_min_score
        if least is None:
            return self.found
        entries, names = self.signage.entries, self.venue.landmark
        return {lid: xy for lid, xy in self.found.items() if entries[names(lid).name].score >= least}

    # ------------------------------------------------------------ signage understanding (IV-B)

    def _understand_signage(self, obs: Observation, step: AgentStep) -> None:
        t0 = time.perf_counter()
        due = obs.t - self._last_perception >= self.run.perception_period_s - 1e-9
        if due and obs.rgb is not None and obs.depth is not None:
            self._last_perception = obs.t
            if self._reads_coverage:
                self.coverage.observe(self.grid, obs.world_T_camera, obs.intrinsics)
            if self.run.wall_views is None:
                step.regions = self.parts.spotter.spot(obs.rgb)
            else:
                step.regions = spot_with_wall_views(self.parts.spotter, obs, self.run.wall_views)
            for inst in self.parts.fusion.integrate(step.regions, obs):
                recognition = self._recognise(inst, obs.t)
                if recognition is not None:
                    step.recognitions.append(recognition)
        self.perception_ms.append(1000 * (time.perf_counter() - t0))

    def _recognise(self, inst: TextInstance, t: float) -> Recognition | None:
        """Eq. 1 for one touched instance; a Recognition when it names a landmark for the first time."""
        recognizer, gamma = self.parts.recognizer, self.parts.recognizer.params.gamma_recall
        run = self.run
        cands = self._candidates(inst.centroid)
        evidence = inst.evidence()  # decodes the instance's crop: once for both rankings
        ranked = recognizer.rank(evidence, cands)
        accept_wide, note_wide = run.unrestricted_accept is not None, run.viewpoint_scores != "candidates"
        if cands is not None and (accept_wide or note_wide) and (not ranked or ranked[0].score < gamma):
            wide = recognizer.rank(evidence, None)
            unfound = next((m for m in wide if self._may_be_unfound_sign(m.name, inst)), None) if note_wide else None
            if unfound is not None:  # s_v: a closer look may read there a landmark the map puts elsewhere
                inst.note_match(unfound.name, unfound.score)
            if wide and accept_wide and wide[0].score >= run.unrestricted_accept:
                # Eq. 1 restricts to h-hop neighbours; a very strong match outside them
                # is still taken, so one missed sign cannot cut the route (beyond the paper)
                ranked = wide
        if not ranked:
            return None
        top = ranked[0]
        inst.note_match(top.name, top.score)
        if top.score < gamma or (top.name, inst.id) in self._rejected or inst.views < run.recognition_min_views:
            return None
        lid = self.id_of_name[top.name]
        before = self.signage.entries.get(top.name)
        new = self.signage.update(top.name, inst, top.score, t)
        entry = self.signage.entries[top.name]
        self.found[lid] = np.asarray(entry.centroid[:2])
        self.last_id = lid
        regrounded = before is not None and entry.instance_id != before.instance_id
        if not (new or regrounded):
            return None
        recognition = Recognition(t, top.name, lid, top.score, tuple(map(float, inst.centroid)), inst.id, regrounded)
        self.recognitions.append(recognition)
        if regrounded:
            log.info("t=%.1f %s placed at another sign that matches it better (%.2f)", t, top.name, top.score)
        else:
            log.info("t=%.1f recognised %s (%.2f)", t, top.name, top.score)
        return recognition

    def _may_be_unfound_sign(self, name: str, inst: TextInstance) -> bool:
        """``inst``'s sign may be that of landmark ``name``, not found yet, for its viewpoint's s_v
        (run.viewpoint_scores): anywhere, or only within control.unfound_place_sigmas standard deviations of
        where the aligned venue map puts it (nowhere before the map is aligned)."""
        if name in self.signage.entries:
            return False
        if self.run.viewpoint_scores == "all_landmarks":
            return True
        place = self._unfound_place(self.id_of_name[name])
        if place is None:
            return False
        xy, std = place
        return float(np.linalg.norm(np.asarray(inst.centroid[:2]) - xy)) <= self.control.unfound_place_sigmas * std

    def _candidates(self, centroid) -> set[str] | None:
        """NN(G, tau_{t-1}, h) of Eq. 1, plus the landmarks the aligned venue map puts near the sign
        (run.candidate_radius_m) and g where its place's uncertainty reaches the sign
        (run.subgoal_candidate_sigmas)."""
        cands = candidate_names(self.route.graph, self.last_id, self.parts.recognizer.params.h)
        radius, T = self.run.candidate_radius_m, self.alignment
        if cands is None or T is None:
            return cands
        sign_xy = np.asarray(centroid[:2], float)
        if radius is not None:
            ids = list(self.venue_xy)
            predicted = T.place(np.array([self.venue_xy[i] for i in ids]))
            near = np.linalg.norm(predicted - sign_xy, axis=1) <= radius
            cands = cands | {self.venue.landmark(i).name for i, close in zip(ids, near) if close}
        sigmas, g = self.run.subgoal_candidate_sigmas, self.next_id
        if sigmas is not None and g is not None and g not in self.anchors:
            xy, std = self._unfound_place(g)
            if float(np.linalg.norm(sign_xy - xy)) <= max(radius or 0.0, sigmas * std):
                cands = cands | {self.venue.landmark(g).name}
        return cands

    @property
    def _reads_coverage(self) -> bool:
        run = self.run
        return (run.subgoal_retire_seen, run.facade_viewpoint_score, run.subgoal_facade_score) != (None, None, None)

    def _viewpoints(self, t: float) -> list[Viewpoint]:
        run, recognizer = self.run, self.parts.recognizer
        confirm = run.confirm_score if run.confirm_score is not None else recognizer.params.gamma_recall
        confirmed = {name: e for name, e in self.signage.entries.items() if e.score >= confirm}
        min_score = run.viewpoint_min_score
        if run.revisit_min_score is not None and self.goals.frontiers_detected == 0:
            min_score = min(min_score, run.revisit_min_score)  # nothing left to explore: look again at weak ones
        viewpoints = sign_viewpoints(
            self.parts.fusion.instances,
            confirmed,
            self.grid,
            self.goals.visited,
            min_score,
            confirm,
            self.control.found_nearby_m,
            run.viewpoint_distance_m,
            run.viewpoint_facing,
        )
        return viewpoints + self._predicted_place_viewpoints() + self._facade_viewpoints(t)

    def _predicted_place_viewpoints(self) -> list[Viewpoint]:
        """Viewpoints facing the walls at the predicted places of g and, once nothing is left to explore, of
        every landmark not found yet (run.predicted_viewpoint_score)."""
        score, T = self.run.predicted_viewpoint_score, self.alignment
        if score is None or T is None:
            return []
        wanted = [self.next_id] if self.subgoal is not None and self.next_id is not None else []
        if self.goals.frontiers_detected == 0:
            anchors = self.anchors
            wanted += [lid for lid in self.place_viewpoint_id if lid not in anchors and lid not in wanted]
        out = []
        for lid in wanted:
            vid = self.place_viewpoint_id[lid]
            if vid in self.goals.visited:
                continue
            place = T.place(self.venue_xy[lid])[0]
            pose = predicted_place_viewpoint(
                self.grid, place, self.control.predicted_place_radius_m, self.run.viewpoint_distance_m
            )
            if pose is not None:
                out.append(Viewpoint(pose, score, vid))
        return out

    def _facade_viewpoints(self, t: float) -> list[Viewpoint]:
        """Viewpoints head-on to walls the camera has not seen: near g (run.subgoal_facade_score) and, once no
        frontier is left, everywhere (run.facade_viewpoint_score, raised near the predicted places of the
        landmarks not found: control.facade_place_gain); made again each replanning period."""
        run, grid = self.run, self.grid
        if run.facade_viewpoint_score is None and run.subgoal_facade_score is None:
            return []
        made, cached = self._facades
        if t - made < run.replan_s:
            return [v for v in cached if v.instance_id not in self.goals.visited]
        out: dict[int, Viewpoint] = {}
        spacing = self.control.facade_spacing_m
        if run.facade_viewpoint_score is not None and self.goals.frontiers_detected == 0:
            cells = self.coverage.unseen_frontage(grid)
            places = self._unfound_places()
            gain = self.control.facade_place_gain
            for vid, pose in facade_viewpoints(grid, cells, run.viewpoint_distance_m, spacing):
                xy = np.array([pose.x, pose.y])
                near = max((math.exp(-0.5 * (np.linalg.norm(xy - p) / s) ** 2) for p, s in places), default=0.0)
                out[vid] = Viewpoint(pose, run.facade_viewpoint_score * (1.0 + gain * near), vid)
        if run.subgoal_facade_score is not None and self.subgoal is not None:
            radius, place = self._radius(self.next_id), self._looked_for_at(self.subgoal)
            cells = self.coverage.unseen_frontage(grid, grid.window_around(place, radius))
            cells = cells[np.linalg.norm(grid.to_world(cells) - place, axis=1) <= radius]
            for vid, pose in facade_viewpoints(grid, cells, run.viewpoint_distance_m, spacing):
                out[vid] = Viewpoint(pose, max(run.subgoal_facade_score, out[vid].score if vid in out else 0.0), vid)
        self._facades = (t, list(out.values()))
        return [v for v in out.values() if v.instance_id not in self.goals.visited]

    def _unfound_places(self) -> list[tuple[np.ndarray, float]]:
        """Where the aligned venue map puts each landmark not found yet, and how uncertainly (m; at least
        control.subgoal_seen_radius_m); none before the map is aligned."""
        anchors = self.anchors
        return [place for lid in self.venue_xy if lid not in anchors and (place := self._unfound_place(lid))]

    def _unfound_place(self, lid: str) -> tuple[np.ndarray, float] | None:
        """Where the aligned venue map puts landmark ``lid`` and its standard deviation (m; at least
        control.subgoal_seen_radius_m); None before the map is aligned."""
        T = self.alignment
        if T is None:
            return None
        return T.place(self.venue_xy[lid])[0], max(self.control.subgoal_seen_radius_m, self._position_std(T, lid))

    # ------------------------------------------------------------ the venue map in the world (IV-C)

    def _align(self, pose: Pose2D, t: float) -> None:
        for lid in set(self._suspects) & set(self.found):  # found again at another sign: that one it is
            del self._suspects[lid]
        anchors = self.anchors
        tentative = [lid for lid in self.found if lid not in anchors]
        ids = list(anchors) + tentative + list(self._suspects)
        T = self._fit(ids)
        judged = T is not None and T.inliers + len(T.outliers) >= len(ids)  # each agreed with the fit or was refused
        if T is not None and len(ids) > len(anchors) and not judged:  # too few agree to judge the others: anchors only
            ids = list(anchors)
            T = self._fit(ids)
        if T is not None:
            outliers = {ids[k] for k in T.outliers}
            for lid in ids:
                if lid in self.found and lid in outliers:
                    self._drop_landmark(lid, t)
                elif lid in self._suspects and lid not in outliers and len(anchors) >= self.RESTORE_MIN_FOUND:
                    self._restore_landmark(lid, t)
            self.alignment = T
            self.subgoal = self._subgoal(T, pose, t)

    def _fit(self, ids: list[str]) -> Similarity2D | None:
        """The aligner's venue-map-to-world fit of the landmarks ``ids`` (found ones, then dropped ones)."""
        world = [self.found[i] if i in self.found else self._suspects[i].centroid[:2] for i in ids]
        observed = np.array([inst.centroid[:2] for inst in self.parts.fusion.instances]).reshape(-1, 2)
        return self.parts.aligner.fit(
            np.array([self.venue_xy[i] for i in ids]),
            np.array(world, float).reshape(-1, 2),
            np.array(list(self.venue_xy.values())),
            observed,
        )

    def _drop_landmark(self, lid: str, t: float) -> None:
        """A recognised landmark whose sign does not fit the alignment of the others: a false recognition,
        set aside (its sign is not taken for it again) so that the true sign can still be found. With
        run.restore_dropped it is still fitted: should more landmarks show that the map, not the sign, was off,
        it comes back."""
        name = self.venue.landmark(lid).name
        entry = self.signage.entries.pop(name, None)
        self.found.pop(lid, None)
        if entry is not None:
            self._rejected.add((name, entry.instance_id))
            if self.run.restore_dropped:
                self._suspects[lid] = entry
        if self.last_id == lid:
            self.last_id = next(reversed(self.found), None)
        self.dropped.append((t, name))
        log.info("t=%.1f dropping landmark %s: its sign does not fit the venue map's alignment", t, name)

    def _restore_landmark(self, lid: str, t: float) -> None:
        """A dropped landmark that a fit of more landmarks agrees with: found after all."""
        entry = self._suspects.pop(lid)
        name = self.venue.landmark(lid).name
        self.signage.entries[name] = entry
        self._rejected.discard((name, entry.instance_id))
        self.found[lid] = np.asarray(entry.centroid[:2])
        self.restored.append((t, name))
        log.info("t=%.1f landmark %s back: the alignment of more landmarks agrees with its sign", t, name)

    def _subgoal(self, T: Similarity2D, pose: Pose2D, t: float) -> np.ndarray | None:
        """Where the aligned venue map puts the next route landmark (the g of Eq. 3), or None.

        The route goes on from tau_{t-1} or, with ``run.route_from: last_found``,
        from the landmark found last.

        The next landmark is passed over, so one miss cannot hold the robot in
        place, when the robot has stood near its predicted place
        (``control.subgoal_near_m``) for ``run.subgoal_patience_s`` without
        recognising it (it comes back when the rest are found), and, with
        ``run.subgoal_retire_seen``, once the camera has looked at the walls
        there and read no sign of it (it comes back when the alignment moves its
        place: the map said where it was wrongly; with
        ``run.subgoal_retire_max_std_m``, only while the alignment places g
        that well: a place 30 m off is not ruled out by looking 5 m round it; with
        ``run.retired_widen``, when the route has nothing else left, looked for
        again farther round its place), and, with ``run.subgoal_budget_factor``,
        once it has pulled the robot that many times the drive to it without
        being recognised (wherever the robot is: a landmark it cannot get near or
        cannot read does not hold the search; it comes back as by patience; with
        ``run.subgoal_budget_search_sigmas``, the drive counted reaches that many
        of g's standard deviations beyond g). ``subgoal_std`` is how well the
        found landmarks pin g down (the planner may weigh Eq. 3 by it); with
        ``run.subgoal_max_std_m`` set, None while that is too loose.
        """
        run, anchors = self.run, self.anchors
        found = set(anchors)
        # anchors keep the order landmarks were first found in (reading one again does not move it)
        last_id = self.last_id if run.route_from == "last_recognised" else next(reversed(anchors), None)
        self._bring_back_mispredicted(T, t)

        def next_on_route() -> str | None:
            if not last_id:
                return None
            skip = found | set(self._passed)
            if run.route_from == "robot":
                return self._next_from_robot(T, pose, skip)
            return self.route.next_after(last_id, skip)

        nxt = next_on_route()
        patient = {lid for lid, where in self._passed.items() if where is None}
        if nxt is None and patient - found:
            for lid in patient:
                del self._passed[lid]
            nxt = next_on_route()
        if nxt is None and run.retired_widen is not None and self._widen_retired(found):
            nxt = next_on_route()
        self.subgoal_std, self.next_id = None, nxt
        if nxt is None:
            return None
        g = T.place(self.venue_xy[nxt])[0]
        if not self.subgoals or self.subgoals[-1][1] != nxt:
            self.subgoals.append((t, nxt, float(g[0]), float(g[1])))
        if self._g_since is None or self._g_since[0] != nxt:
            self._g_since = (nxt, t, math.hypot(g[0] - pose.x, g[1] - pose.y))
        self.subgoal_std = self._position_std(T, nxt)
        # the predicted-place viewpoint looks at g's place only, not at the widened search round it
        looked_at = nxt not in self._look_radius and self.place_viewpoint_id[nxt] in self.goals.visited
        pinned = run.subgoal_retire_max_std_m is None or self.subgoal_std <= run.subgoal_retire_max_std_m
        if looked_at or (pinned and self._place_seen(g, self._radius(nxt))):
            how = "looked at from its predicted-place viewpoint" if looked_at else "seen"
            log.info("t=%.1f retiring landmark %s: its predicted place was %s and no sign of it read", t, nxt, how)
            self._passed[nxt] = g
            self.retired.append((t, self.venue.landmark(nxt).name))
        elif (
            run.subgoal_patience_s is not None
            and math.hypot(g[0] - pose.x, g[1] - pose.y) < self.control.subgoal_near_m
        ):
            since = self._near_since.setdefault(nxt, t)
            if t - since > run.subgoal_patience_s:
                log.info("t=%.1f passing over landmark %s: not recognised near its predicted place", t, nxt)
                self._passed[nxt] = None
                self._near_since.pop(nxt)
        if nxt not in self._passed and self._over_budget(t, g):
            log.info("t=%.1f passing over landmark %s: not recognised in the time given to it", t, nxt)
            self._passed[nxt] = None
            self.timed_out.append((t, self.venue.landmark(nxt).name))
            self._g_since = None  # should it come back, its time starts again
        if run.subgoal_max_std_m is not None and self.subgoal_std > run.subgoal_max_std_m:
            return None
        return self._search_place(g, t)

    def _next_from_robot(self, T: Similarity2D, pose: Pose2D, skip: set[str]) -> str | None:
        """run.route_from 'robot': the first landmark of the shortest open path from the robot's place over
        those not in ``skip``, its first leg the way to where ``T`` puts each (in venue-map units). Chosen
        once each time the landmarks left change (one found, passed over or back), so g does not swing as
        the robot moves."""
        key = frozenset(skip)
        if self._route_pick is None or self._route_pick[0] != key:
            legs = {
                lid: math.dist(T.place(self.venue_xy[lid])[0], (pose.x, pose.y)) / T.scale
                for lid in self.route.order
                if lid not in key
            }
            self._route_pick = (key, self.route.next_from(legs))
        return self._route_pick[1]

    def _search_place(self, g: np.ndarray, t: float) -> np.ndarray:
        """Where Eq. 3 steers for g (run.subgoal_search_sigmas): g until the walls where its sign is looked for
        (_looked_for_at) have been seen without it; then the unseen wall stretch or frontier within that many
        of g's standard deviations that is nearest to g, the likeliest place of its sign not looked at yet (the
        alignment's error is about isotropic round g), or g when there is none. Made again each replanning
        period."""
        sigmas = self.run.subgoal_search_sigmas
        if sigmas is None or self.subgoal_std is None:
            return g
        made, lid, place = self._search
        if lid == self.next_id and t - made < self.run.replan_s:
            return place
        place = g
        if self._place_seen(g, self._radius(self.next_id)):
            place = self._nearest_unseen(g, max(self.control.subgoal_seen_radius_m, sigmas * self.subgoal_std))
        self._search = (t, self.next_id, place)
        return place

    def _nearest_unseen(self, g: np.ndarray, reach: float) -> np.ndarray:
        """The unseen wall stretch (control.search_min_frontage_m or longer) or frontier nearest to g within
        ``reach`` (m); g when there is none."""
        grid = self.grid
        window = grid.window_around(g, reach)
        cells = self.coverage.unseen_frontage(grid, window)
        walls = grid.to_world(_long_stretches(cells, window, self.control.search_min_frontage_m / grid.resolution))
        frontiers = np.array([f.xy for f in self.goals.frontiers], float).reshape(-1, 2)
        candidates = np.vstack([walls.reshape(-1, 2), frontiers])
        if not len(candidates):
            return g
        d = np.linalg.norm(candidates - g, axis=1)
        return candidates[int(np.argmin(d))] if d.min() <= reach else g

    def _over_budget(self, t: float, g: np.ndarray) -> bool:
        """g has pulled the robot longer than run.subgoal_budget_factor allows (see _subgoal); with
        control.subgoal_budget_spares_approach, not while the robot drives to a viewpoint on g's walls, up to
        twice that time."""
        factor = self.run.subgoal_budget_factor
        if factor is None or self._g_since is None:
            return False
        lid, since, distance = self._g_since
        sigmas = self.run.subgoal_budget_search_sigmas
        if sigmas is not None and self.subgoal_std is not None:
            distance += sigmas * self.subgoal_std
        budget = max(self.control.subgoal_budget_min_s, factor * distance / self.robot.v_max)
        if t - since <= budget:
            return False
        if self.control.subgoal_budget_spares_approach and t - since <= 2 * budget and self._approaching(g):
            if lid not in self._spared:
                log.info("t=%.1f landmark %s's time is up, held while the robot drives to look at its walls", t, lid)
                self._spared.add(lid)
            return False
        return True

    def _approaching(self, g: np.ndarray) -> bool:
        """The robot's goal is a viewpoint within reach of a wall where g's sign is looked for: round g's place,
        or round where it is searched for (the places g's own viewpoints face, _facade_viewpoints)."""
        goal = self.goals.goal
        if goal is None or goal.kind != "viewpoint":
            return False
        reach = self._radius(self.next_id) + self.run.viewpoint_distance_m
        places = [g] if self.subgoal is None else [g, self.subgoal]
        return any(math.dist(goal.xy, self._looked_for_at(p)) <= reach for p in places)

    def _radius(self, lid: str | None) -> float:
        """How far round its predicted place landmark ``lid``'s walls are looked at (m)."""
        return self._look_radius.get(lid, self.control.subgoal_seen_radius_m)

    def _widen_retired(self, found: set[str]) -> bool:
        """Bring back, with a wider search (run.retired_widen), the landmarks retired by their seen place and
        not found; True if any came back. One retired at control.retired_max_radius_m stays retired."""
        widest = self.control.retired_max_radius_m
        back = [
            lid
            for lid, where in self._passed.items()
            if where is not None and lid not in found and self._radius(lid) < widest
        ]
        for lid in back:
            self._look_radius[lid] = min(widest, self._radius(lid) * self.run.retired_widen)
            del self._passed[lid]
            log.info("landmark %s back on the route: its walls looked at within %.0f m", lid, self._look_radius[lid])
        return bool(back)

    def _position_std(self, T: Similarity2D, lid: str) -> float:
        """Standard deviation (m) of where ``T`` puts landmark ``lid``: from the filter's covariance when the
        aligner keeps one, else from the found landmarks' layout (alignment.prediction_std)."""
        if T.covariance is not None:
            return float(T.position_std(self.venue_xy[lid])[0])
        sigma = max(self.run.landmark_sigma_m, T.rms)
        return float(prediction_std([self.venue_xy[i] for i in self.anchors], self.venue_xy[lid], sigma)[0])

    def _place_seen(self, g: np.ndarray, radius: float) -> bool:
        """The walls within ``radius`` of where g's sign would be were in the camera's view
        (run.subgoal_retire_seen)."""
        share = self.run.subgoal_retire_seen
        if share is None:
            return False
        c = self.control
        walls, seen = self.coverage.seen_share(self.grid, self._looked_for_at(g), radius)
        return walls * self.grid.resolution >= c.subgoal_seen_min_walls_m and seen >= share

    def _looked_for_at(self, g: np.ndarray) -> np.ndarray:
        """Where the sign of a landmark the venue map puts at ``g`` is looked for: g, or, with
        control.place_facade_m, the facade nearest to a g deep in its block that no frontier leads nearer to."""
        c = self.control
        if c.place_facade_m is None:
            return g
        walls_m = len(self.grid.occupied_within(g, c.subgoal_seen_radius_m)) * self.grid.resolution
        if walls_m >= c.subgoal_seen_min_walls_m:
            return g
        facade = self.grid.nearest_frontage(g, c.place_facade_m)
        if facade is None:
            return g
        wall, d = facade
        reach = d + c.subgoal_seen_radius_m
        if any(math.dist(f.xy, g) < reach for f in self.goals.frontiers):
            return g  # an unexplored way may lead nearer to g than that wall
        if c.place_facade_walled_in and not self.grid.walled_in(g, [f.xy for f in self.goals.frontiers]):
            return g  # a frontier leads into the unknown space g is in: not a block, the way there not known yet
        return wall

    def _bring_back_mispredicted(self, T: Similarity2D, t: float) -> None:
        """A retired landmark comes back once the alignment puts it elsewhere than where it was looked for."""
        radius = self.control.subgoal_seen_radius_m
        for lid, where in list(self._passed.items()):
            if where is not None and float(np.linalg.norm(T.place(self.venue_xy[lid])[0] - where)) > radius:
                log.info("t=%.1f landmark %s back on the route: the alignment moved its predicted place", t, lid)
                del self._passed[lid]
                self.goals.visited.discard(self.place_viewpoint_id[lid])  # to be looked at where it is now

    # ------------------------------------------------------------ stopping and metrics

    def _search_over(self, t: float) -> str | None:
        if self.all_landmarks_found():
            return "all_landmarks"
        if t >= self.run.max_sim_time_s:
            return "time_limit"
        return None

    def metrics(self, stop_reason: str, wall_s: float) -> dict[str, Any]:
        """What the agent can say about its own episode, with no ground truth."""
        t = self.trajectory[-1][0] if self.trajectory else 0.0
        xy = np.array([(x, y) for _, x, y, _ in self.trajectory]).reshape(-1, 2)
        odometry_m = float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))) if len(xy) > 1 else 0.0
        T = self.alignment
        return {
            "landmarks_on_map": len(self.id_of_name),
            "landmarks_recognized": sorted({r.name for r in self.recognitions}),
            "sim_time_s": round(t, 2),
            "wall_time_s": round(wall_s, 2),
            "realtime_factor": round(t / wall_s, 2) if wall_s > 0 else None,
            "path_length_m": round(odometry_m, 2),
            "stop_reason": stop_reason,
            "landmarks_dropped": [{"t": t, "name": name} for t, name in self.dropped],
            "landmarks_restored": [{"t": t, "name": name} for t, name in self.restored],
            "landmarks_retired": [{"t": t, "name": name} for t, name in self.retired],
            "landmarks_timed_out": [{"t": t, "name": name} for t, name in self.timed_out],
            "replan_ms_median": _median(self.goals.replan_ms),
            "tight_path_attempts": self.goals.tight_paths,
            "backoffs": self.goals.backoffs,
            "retraces": self.goals.retraces,
            "perception_ms_median": _median(self.perception_ms),
            "alignment": None
            if T is None
            else {
                "scale": T.scale,
                "theta_deg": math.degrees(T.theta),
                "t": list(T.t),
                "inliers": T.inliers,
                "rms_m": T.rms,
            },
        }


def _median(values: list[float]) -> float | None:
    return round(float(np.median(values)), 2) if values else None


def _long_stretches(cells: np.ndarray, window: tuple[slice, slice], min_cells: float) -> np.ndarray:
    """The (row, col) cells of ``cells`` (inside ``window`` of the grid) whose 8-connected stretch has at least
    ``min_cells`` of them."""
    from scipy import ndimage

    if not len(cells):
        return cells
    rs, cs = window
    mask = np.zeros((rs.stop - rs.start, cs.stop - cs.start), bool)
    mask[cells[:, 0] - rs.start, cells[:, 1] - cs.start] = True
    labels, _ = ndimage.label(mask, np.ones((3, 3), bool))
    sizes = np.bincount(labels.ravel())
    keep = sizes[labels[cells[:, 0] - rs.start, cells[:, 1] - cs.start]] >= min_cells
    return cells[keep]
