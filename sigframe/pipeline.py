"""Algorithm 1 of the paper: signage-aware exploration using venue maps, over any environment.

Every stage comes from the config: environment, mapper, frontier detector,
spotter, (generator,) recognizer, fusion, route, aligner, planner and path
planner. The loop stops when every route landmark is recognised, when no
frontier and no unvisited viewpoint is left, when the robot is stuck, or at
``run.max_sim_time_s``; ``stop_reason`` says which.
"""

from __future__ import annotations

import json
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .alignment import Similarity2D, prediction_std, venue_to_right_handed
from .config import PipelineConfig
from .errors import ConfigError
from .oracle import explored_fraction
from .registry import Kind
from .signage import SignageMap, candidate_names
from .types import Goal, PathCommand, Pose2D, VelocityCommand, Viewpoint

log = logging.getLogger(__name__)

REQUIRED = (Kind.ENVIRONMENT, Kind.MAPPER, Kind.FRONTIER_DETECTOR, Kind.SPOTTER, Kind.RECOGNIZER,
            Kind.FUSION, Kind.ROUTE, Kind.ALIGNER, Kind.PLANNER, Kind.PATH_PLANNER)


@dataclass
class Recognition:
    t: float
    name: str
    score: float
    centroid: tuple[float, float, float]
    correct: bool


@dataclass
class EpisodeLog:
    trajectory: list[tuple[float, float, float, float]] = field(default_factory=list)  # t, x, y, yaw (true)
    recognitions: list[Recognition] = field(default_factory=list)
    goals: list[tuple[float, str, float, float]] = field(default_factory=list)
    replan_ms: list[float] = field(default_factory=list)
    perception_ms: list[float] = field(default_factory=list)
    alignment: Similarity2D | None = None
    frontiers: list = field(default_factory=list)
    viewpoints: list = field(default_factory=list)
    subgoals: list[tuple[float, str, float, float]] = field(default_factory=list)  # t, landmark id, x, y


def place_viewpoint(centroid, normal, grid, distance: float) -> Pose2D | None:
    """A free pose ``distance`` m in front of a sign (along the side it was read from), facing it.

    Tries the distance, then 1 m closer and 1 m further; None when none is free.
    """
    from .mapping import FREE

    if normal is None:
        return None
    n = np.asarray(normal, float) / (np.linalg.norm(normal) or 1.0)
    for d in (distance, distance - 1.0, distance + 1.0):
        xy = np.asarray(centroid[:2], float) + n * d
        if d > 0.5 and grid.state_at(xy) == FREE:
            return Pose2D(float(xy[0]), float(xy[1]), math.atan2(-n[1], -n[0]))
    return None


class Episode:
    """One run of Algorithm 1 from a validated config."""

    def __init__(self, cfg: PipelineConfig) -> None:
        missing = [k.value for k in REQUIRED if k not in cfg.components]
        if missing:
            raise ConfigError(f"{cfg.source}: `sigframe run` needs sections: {', '.join(missing)}")
        self.cfg = cfg
        c = cfg.components
        self.env = c[Kind.ENVIRONMENT].build()
        self.mapper = c[Kind.MAPPER].build()
        self.frontier_detector = c[Kind.FRONTIER_DETECTOR].build()
        self.spotter = c[Kind.SPOTTER].build()
        self.generator = c[Kind.GENERATOR].build() if Kind.GENERATOR in c else None
        self.recognizer = c[Kind.RECOGNIZER].build()
        self.fusion = c[Kind.FUSION].build()
        self.route_planner = c[Kind.ROUTE].build()
        self.aligner = c[Kind.ALIGNER].build()
        self.planner = c[Kind.PLANNER].build()
        self.path_planner = c[Kind.PATH_PLANNER].build()
        self.log = EpisodeLog()
        self.signage = SignageMap()
        self._passed: set[str] = set()  # route landmarks passed over for now (see _subgoal)
        self._near_since: dict[str, float] = {}

    # ------------------------------------------------------------ helpers

    def _truth_check(self, name: str, centroid: np.ndarray) -> bool:
        """Scoring only: is a sign of a shop called ``name`` within 10 m of where it was recognised?

        The tolerance covers depth noise of far views (D455: 1 m at 14 m); it
        still catches a right name read off another shop's sign."""
        for sign in self.env.truth().landmark_signs:
            if sign.text == name and math.dist(sign.centre[:2], centroid[:2]) < 10.0:
                return True
        return False

    def run(self, progress=None, recorder=None) -> dict[str, Any]:
        """Algorithm 1 until a stop condition; the metrics. ``recorder``: a RerunRecorder (or alike)."""
        run = self.cfg.run
        wall0 = time.perf_counter()
        obs = self.env.reset(run.seed)
        venue = self.env.venue_map()
        route = self.route_planner.plan(venue, seed=run.seed)
        self.recognizer.prepare(venue.names, self.spotter, self.generator)
        venue_xy = {lm.id: p for lm, p in zip(venue.landmarks, venue_to_right_handed([lm.position for lm in venue.landmarks], venue.frame))}
        id_of_name = {}
        for lm in venue.landmarks:
            id_of_name.setdefault(lm.name, lm.id)
        h = getattr(self.recognizer.params, "h", 1)
        # plan with a safety margin over the footprint: the map is noisy near walls
        radius = getattr(getattr(self.env.params, "robot", None), "radius_m", 0.3) + run.safety_margin_m
        found: dict[str, np.ndarray] = {}  # landmark id -> world centroid
        last_id: str | None = None
        visited_instances: set[int] = set()
        blacklist: list[tuple[float, float, float]] = []  # x, y, until_t
        goal: Goal | None = None
        path: list[tuple[float, float]] | None = None
        last_replan = -1e9
        failures = 0
        bumps = 0
        goal_started, goal_d0 = 0.0, 0.0
        last_perception = -1e9
        eta = getattr(self.planner.params, "eta", 0.1)
        subgoal = None
        stop_reason = "time_limit"
        truth_names = {s.name for s in self.env.truth().shops}
        signs_total = len(truth_names & set(venue.names))
        wrong: set[str] = set()
        t = 0.0
        while True:
            t = obs.t
            pose = obs.pose
            true = self.env.true_pose()
            self.log.trajectory.append((t, true.x, true.y, true.yaw))
            # --- mapping (Alg. 1 line 3)
            self.mapper.integrate(obs)
            grid = self.mapper.grid
            # --- signage understanding (lines 5-11)
            t0 = time.perf_counter()
            perceive = t - last_perception >= run.perception_period_s - 1e-9
            regions = None
            if perceive and obs.rgb is not None and obs.depth is not None:
                last_perception = t
                regions = self.spotter.spot(obs.rgb)
                for inst in self.fusion.integrate(regions, obs):
                    cands = self._candidates(route.graph, last_id, h, inst.centroid, venue, venue_xy)
                    ranked = self.recognizer.rank(inst.evidence(), cands)
                    if cands is not None and run.unrestricted_accept is not None and (
                            not ranked or ranked[0].score < self.recognizer.params.gamma_recall):
                        # Eq. 1 restricts to h-hop neighbours; a very strong match outside them
                        # is still taken, so one missed sign cannot cut the route (beyond the paper)
                        wide = self.recognizer.rank(inst.evidence(), None)
                        if wide and wide[0].score >= run.unrestricted_accept:
                            ranked = wide
                    if not ranked:
                        continue
                    top = ranked[0]
                    inst.note_match(top.name, top.score)
                    if top.score >= self.recognizer.params.gamma_recall:
                        lid = id_of_name[top.name]
                        new = self.signage.update(top.name, inst, top.score, t)
                        if new:
                            ok = self._truth_check(top.name, inst.centroid)
                            self.log.recognitions.append(Recognition(t, top.name, top.score, tuple(map(float, inst.centroid)), ok))
                            if not ok:
                                wrong.add(top.name)
                            log.info("t=%.1f recognised %s (%.2f)%s", t, top.name, top.score, "" if ok else " WRONG")
                            if recorder is not None:
                                recorder.event(t, f"recognised {top.name} ({top.score:.2f})" + ("" if ok else ", WRONG"))
                        found[lid] = np.asarray(self.signage.entries[top.name].centroid[:2])
                        last_id = lid
            self.log.perception_ms.append(1000 * (time.perf_counter() - t0))
            # --- viewpoints of sign candidates
            viewpoints = self._viewpoints(grid, visited_instances, run)
            # --- alignment and the next landmark's direction (Eq. 3)
            if len(found) >= 2:
                ids = list(found)
                observed = np.array([inst.centroid[:2] for inst in self.fusion.instances]).reshape(-1, 2)
                T = self.aligner.fit(np.array([venue_xy[i] for i in ids]), np.array([found[i] for i in ids]),
                                     np.array(list(venue_xy.values())), observed)
                if T is not None:
                    self.log.alignment = T
                    subgoal = self._subgoal(route, last_id, set(found), T, venue_xy, pose, t)
            # --- stop conditions
            if signs_total and all(route_id in found for route_id in route.order if venue.landmark(route_id).name in truth_names):
                stop_reason = "all_landmarks"
                break
            if t >= run.max_sim_time_s:
                stop_reason = "time_limit"
                break
            # --- next best pose and path (lines 13-14)
            reached = goal is not None and math.hypot(goal.xy[0] - pose.x, goal.xy[1] - pose.y) < 0.6
            if obs.meta.get("bumped") and goal is not None and not reached:
                bumps += 1
                if bumps >= 3:  # blocked on the way: try elsewhere for a while
                    blacklist.append((goal.xy[0], goal.xy[1], t + 30.0))
                    goal, path, bumps = None, None, 0
            else:
                bumps = 0
            if reached and goal.kind == "viewpoint" and goal.ref is not None:
                visited_instances.add(goal.ref)
            if goal is None or reached or path is None or t - last_replan >= run.replan_s:
                t0 = time.perf_counter()
                detected = self.frontier_detector.detect(grid, pose)
                frontiers = [f for f in detected
                             if not any(math.hypot(f.xy[0] - bx, f.xy[1] - by) < 1.5 and t < until for bx, by, until in blacklist)]
                candidates_v = [v for v in viewpoints if v.instance_id not in visited_instances]
                best = self.planner.select(pose, frontiers, candidates_v, subgoal)
                here = (pose.x, pose.y)
                if goal is not None and not reached and t - goal_started > max(30.0, 3.0 * goal_d0 / 0.8):
                    blacklist.append((goal.xy[0], goal.xy[1], t + 60.0))  # taking too long: give up on it
                    if goal.kind == "viewpoint" and goal.ref is not None:
                        visited_instances.add(goal.ref)
                    goal = None
                keep = False
                if goal is not None and not reached and best is not None:
                    # commit to the current goal unless the new one is clearly better (no dithering)
                    valid = (goal.kind == "viewpoint" and any(v.instance_id == goal.ref for v in candidates_v)) or (
                        goal.kind == "frontier" and any(math.dist(f.xy, goal.xy) < 2.0 for f in frontiers))
                    progress_u = eta * (goal_d0 - math.dist(here, goal.xy))
                    keep = valid and best.utility <= goal.utility + progress_u + run.switch_margin
                if not keep:
                    goal = best
                    if goal is not None:
                        goal_started, goal_d0 = t, math.dist(here, goal.xy)
                self.log.frontiers, self.log.viewpoints = frontiers, candidates_v
                last_replan = t
                if goal is None:
                    # explored only when no frontier is left at all: ones set aside for a while
                    # (unreachable or slow just now) come back when their time is up
                    if not detected and not candidates_v and t > 2 * run.step_s:
                        stop_reason = "explored"
                        break
                    path = None
                else:
                    path = self.path_planner.plan(grid, (pose.x, pose.y), goal.xy, radius)
                    self.log.goals.append((t, goal.kind, goal.xy[0], goal.xy[1]))
                    if path is None:
                        failures += 1
                        blacklist.append((goal.xy[0], goal.xy[1], t + 60.0))
                        if goal.kind == "viewpoint" and goal.ref is not None:
                            visited_instances.add(goal.ref)  # unreachable: retire it
                        goal = None
                    else:
                        failures = 0
                self.log.replan_ms.append(1000 * (time.perf_counter() - t0))
                if failures >= run.stuck_limit:
                    stop_reason = "stuck"
                    break
            if path is not None and goal is not None:
                if reached and goal.yaw is not None:
                    err = (goal.yaw - pose.yaw + math.pi) % (2 * math.pi) - math.pi
                    command = VelocityCommand(0.0, float(np.clip(err / run.step_s, -1.0, 1.0)))
                else:
                    command = PathCommand(tuple(path))
            else:  # bounded recovery: turn in place to see more
                command = VelocityCommand(0.0, 0.6)
            if recorder is not None:
                recorder.step(t, obs, regions, grid, self.log.frontiers, self.log.viewpoints, path, goal, subgoal,
                              self.signage, (true.x, true.y))
            obs = self.env.step(command, run.step_s)
            if progress is not None:
                progress(t, len(found), signs_total)
        wall = time.perf_counter() - wall0
        return self._metrics(t, wall, stop_reason, signs_total, wrong)

    def _subgoal(self, route, last_id, found, T, venue_xy, pose, t):
        """Where the aligned venue map puts the next route landmark (the g of Eq. 3), or None.

        A landmark the robot has stood near for ``run.subgoal_patience_s`` without
        recognising it (sign hidden or unreadable) is passed over, so one miss
        cannot hold the robot in place; passed ones come back when the rest are found.
        With ``run.subgoal_max_std_m`` set, None as well while the found landmarks
        pin g down too loosely (close first landmarks send a far g tens of metres
        astray): the planner explores by information gain meanwhile.
        """
        run = self.cfg.run
        patience = run.subgoal_patience_s
        nxt = route.next_after(last_id, found | self._passed) if last_id else None
        if nxt is None and self._passed - found:
            self._passed.clear()
            nxt = route.next_after(last_id, found) if last_id else None
        if nxt is None:
            return None
        g = T.apply(venue_xy[nxt])[0]
        if not self.log.subgoals or self.log.subgoals[-1][1] != nxt:
            self.log.subgoals.append((t, nxt, float(g[0]), float(g[1])))
        if patience is not None and math.hypot(g[0] - pose.x, g[1] - pose.y) < 8.0:
            since = self._near_since.setdefault(nxt, t)
            if t - since > patience:
                log.info("t=%.1f passing over landmark %s: not recognised near its predicted place", t, nxt)
                self._passed.add(nxt)
                self._near_since.pop(nxt)
        if run.subgoal_max_std_m is not None:
            std = prediction_std([venue_xy[i] for i in found], venue_xy[nxt], max(run.landmark_sigma_m, T.rms))[0]
            if std > run.subgoal_max_std_m:
                return None
        return g

    def _candidates(self, graph, last_id, h, centroid, venue, venue_xy) -> set[str] | None:
        """NN(G, tau_{t-1}, h) of Eq. 1, plus the landmarks the aligned venue map puts near the sign."""
        cands = candidate_names(graph, last_id, h)
        radius, T = self.cfg.run.candidate_radius_m, self.log.alignment
        if cands is None or radius is None or T is None:
            return cands
        ids = list(venue_xy)
        predicted = T.apply(np.array([venue_xy[i] for i in ids]))
        near = np.linalg.norm(predicted - np.asarray(centroid[:2]), axis=1) <= radius
        return cands | {venue.landmark(i).name for i, close in zip(ids, near) if close}

    def _viewpoints(self, grid, visited: set[int], run) -> list[Viewpoint]:
        confirm = run.confirm_score if run.confirm_score is not None else self.recognizer.params.gamma_recall
        confirmed = {name: e for name, e in self.signage.entries.items() if e.score >= confirm}
        out = []
        for inst in self.fusion.instances:
            score = inst.best_score
            if score is None or score < run.viewpoint_min_score or inst.id in visited:
                continue
            # a closer look is for signs that may be a landmark not found yet: not for another
            # view of a found one (a strong match, or a weak one next to where it was found)
            done = confirmed.get(inst.best_name)
            if done is not None and (score >= confirm or math.dist(done.centroid[:2], inst.centroid[:2]) < 6.0):
                continue
            pose = place_viewpoint(inst.centroid, inst.normal, grid, run.viewpoint_distance_m)
            if pose is not None:
                out.append(Viewpoint(pose, float(score), inst.id))
        return out

    def _metrics(self, t: float, wall: float, stop_reason: str, signs_total: int, wrong: set[str]) -> dict[str, Any]:
        traj = np.array([(x, y) for _, x, y, _ in self.log.trajectory])
        path_length = float(np.sum(np.linalg.norm(np.diff(traj, axis=0), axis=1))) if len(traj) > 1 else 0.0
        correct = sorted({r.name for r in self.log.recognitions if r.correct})
        return {
            "signs_total": signs_total,
            "signs_recognized": len(correct),
            "false_recognitions": len(wrong),
            "coverage": len(correct) / signs_total if signs_total else 0.0,
            "time_per_sign_s": t / len(correct) if correct else None,
            "sim_time_s": round(t, 2),
            "wall_time_s": round(wall, 2),
            "realtime_factor": round(t / wall, 2) if wall > 0 else None,
            "path_length_m": round(path_length, 2),
            "explored_fraction": round(explored_fraction(self.env.truth(), self.mapper.grid), 3),
            "stop_reason": stop_reason,
            "recognized": correct,
            "wrong": sorted(wrong),
            "first_recognition_s": {r.name: round(r.t, 2) for r in self.log.recognitions if r.correct},
            "replan_ms_median": round(float(np.median(self.log.replan_ms)), 2) if self.log.replan_ms else None,
            "perception_ms_median": round(float(np.median(self.log.perception_ms)), 2) if self.log.perception_ms else None,
            "alignment": None if self.log.alignment is None else {
                "scale": self.log.alignment.scale, "theta_deg": math.degrees(self.log.alignment.theta),
                "t": list(self.log.alignment.t), "inliers": self.log.alignment.inliers, "rms_m": self.log.alignment.rms},
        }

    def close(self) -> None:
        self.env.close()


def run_episode(cfg: PipelineConfig, out: Path, show_progress: bool = True, rerun: Path | None = None) -> dict[str, Any]:
    """Run one episode and write metrics.json, signage_map.json, trajectory.png, config.resolved.yaml.

    ``rerun``: also record the episode to this .rrd file (sigframe.recording).
    """
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    out.mkdir(parents=True, exist_ok=True)
    (out / "config.resolved.yaml").write_text(cfg.to_yaml(), encoding="utf-8")
    recorder = None
    if rerun is not None:
        from .recording import RerunRecorder

        recorder = RerunRecorder(rerun)
    episode = Episode(cfg)
    try:
        with Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.fields[info]}"),
                      TimeElapsedColumn(), disable=not show_progress, transient=False) as bar:
            task = bar.add_task("sim time", total=cfg.run.max_sim_time_s, info="")

            def progress(t, found, total):
                bar.update(task, completed=min(t, cfg.run.max_sim_time_s), info=f"t={t:.0f} s, landmarks {found}/{total}")

            metrics = episode.run(progress, recorder)
        (out / "metrics.json").write_text(json.dumps(metrics, ensure_ascii=False, indent=2), encoding="utf-8")
        episode.signage.ground_regions(episode.mapper.grid)
        episode.signage.write_json(out / "signage_map.json")
        episode.signage.draw(episode.mapper.grid, out / "signage_map.png")
        (out / "trajectory.json").write_text(json.dumps({
            "trajectory": episode.log.trajectory,
            "recognitions": [r.__dict__ for r in episode.log.recognitions],
            "goals": episode.log.goals, "subgoals": episode.log.subgoals}), encoding="utf-8")
        from .viz import draw_episode

        draw_episode(episode, metrics, out / "trajectory.png")
        return metrics
    finally:
        episode.close()
        if recorder is not None:
            recorder.close()
