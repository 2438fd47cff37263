"""Goal keeping (Algorithm 1, lines 13-14): which next best pose to drive to, and when to stop.

The planner scores candidates (Eqs. 3-5); this module turns its choices into
a steady course: it commits to a goal unless a new one is better by
``run.switch_margin`` plus the progress made (no dithering), sets goals aside
for a while when they are blocked, unreachable or take too long, retires
viewpoints once looked at (reached, then turned to face the sign) or given
up, and reports ``explored`` (no frontier and no viewpoint left at all, two
replannings in a row) and
``stuck`` (``run.stuck_limit`` planning failures in a row, over at least
``control.stuck_min_s``). A robot wedged against a wall backs off, and one wedged
again and again in one place drives back out along its own track. Every threshold
is a field of the config's ``control`` section.
"""

from __future__ import annotations

import math
import time
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..types import Frontier, Goal, PathCommand, Pose2D, RobotSpec, VelocityCommand, Viewpoint

if TYPE_CHECKING:
    from ..components import FrontierDetector, PathPlanner, Planner
    from ..config import ControlSection, RunSection
    from ..mapping import OccupancyGrid


TRACK_POINTS = 2000  # poses kept for a retrace: at least 100 m of driving at the 5 cm they are kept apart
TRACK_SPACING_M = 0.05
LOOP_M = 0.1  # a track point this near an earlier one of the way back closes a loop (cut out of it)


@dataclass
class SetAside:
    """A goal position skipped (with the frontiers near it) until ``until`` (simulated seconds)."""

    xy: tuple[float, float]
    until: float


@dataclass
class GoalKeeper:
    """The current goal and path, and the bookkeeping that keeps the robot going."""

    planner: Planner
    frontier_detector: FrontierDetector
    path_planner: PathPlanner
    run: RunSection
    control: ControlSection
    robot: RobotSpec
    goal: Goal | None = None
    path: list[tuple[float, float]] | None = None
    visited: set[int] = field(default_factory=set)  # viewpoint instance ids retired
    set_aside: list[SetAside] = field(default_factory=list)
    # t, kind, x, y and the viewpoint's id (text instances >= 0, predicted places and facades < 0; None: a frontier)
    goals_log: list[tuple[float, str, float, float, int | None]] = field(default_factory=list)
    replan_ms: list[float] = field(default_factory=list)
    tight_paths: int = 0  # goals planned again with control.tight_margin_m
    frontiers: list[Frontier] = field(default_factory=list)  # of the last replanning
    viewpoints: list[Viewpoint] = field(default_factory=list)
    _last_replan: float = -1e9
    _failures: int = 0
    _failing_since: float = 0.0
    _bumps: int = 0
    _bumped_in_a_row: int = 0  # across goals (control.backoff_after_bumps)
    _backoff_until: float = -1e9
    _backoff_turn_until: float = -1e9  # control.backoff_heading open: turning to the way out until then
    _backoff_way: tuple[float, float] = (0.0, -1.0)  # the heading (rad) to travel, +1 forwards or -1 backwards
    backoffs: int = 0  # times the robot backed up, wedged
    # control.retrace_after_backoffs: where the robot has been (its own poses, oldest first), the recent
    # back-offs (t, x, y), and the way back along its track being driven (nearest point first)
    _track: deque = field(default_factory=lambda: deque(maxlen=TRACK_POINTS))
    _wedged_at: list[tuple[float, float, float]] = field(default_factory=list)
    _retrace: list[tuple[float, float]] = field(default_factory=list)
    _retrace_until: float | None = None
    retraces: int = 0  # times the robot drove back along its track, wedged again and again in one place
    _t: float = 0.0
    _goal_started: float = 0.0
    _goal_d0: float = 0.0
    frontiers_detected: int = -1  # at the last replanning, set-aside ones included (-1: none yet)
    replanned: bool = False  # at the last update
    _reached_now: bool = False  # the goal was reached at this step's pose (the command turns to face it)
    _reached_at: tuple[Goal, float] | None = None  # the viewpoint goal being faced, and since when
    # where the path begins when the planner had to start it away from the robot (the robot nearer a wall than
    # the path radius), and how near counts as there; None: the path begins where the robot is
    _entry: tuple[float, float] | None = None
    _entry_tolerance_m: float = 0.0

    @property
    def path_radius(self) -> float:
        """Paths keep the footprint plus a safety margin from walls: the map is noisy near them."""
        return self.robot.radius_m + self.run.safety_margin_m

    def update(
        self,
        grid: OccupancyGrid,
        pose: Pose2D,
        t: float,
        bumped: bool,
        viewpoints: Sequence[Viewpoint],
        subgoal: np.ndarray | None,
        subgoal_std: float | None = None,
    ) -> str | None:
        """Keep or replace the goal and its path for this step; a stop reason, or None to go on.

        ``subgoal_std`` (m): how uncertain the aligned venue map's g is, for planners that weigh it."""
        self.replanned = False
        self._t = t
        if self._retracing(pose, t):
            return None
        self._note_track(pose)
        reached = self._reached_now = self._reached(pose)
        self._back_off_if_wedged(grid, pose, bumped, t)
        self._count_bumps(bumped, reached, t)
        if reached and self.goal.kind == "viewpoint" and self.goal.ref is not None:
            if self._turning_to_face(pose, t):
                return None  # the camera has not looked at the sign yet: keep the goal, turn (see command)
            self.visited.add(self.goal.ref)
        if not (self.goal is None or reached or self.path is None or t - self._last_replan >= self.run.replan_s):
            return None
        self.replanned = True
        t0 = time.perf_counter()
        detected = self.frontier_detector.detect(grid, pose)
        frontiers = [f for f in detected if not self._is_set_aside(f.xy, t)]
        candidates = [v for v in viewpoints if v.instance_id not in self.visited]
        none_before = self.frontiers_detected == 0
        self.frontiers_detected = len(detected)
        self.planner.observe_map(grid)
        best = self.planner.select_under_uncertainty(pose, frontiers, candidates, subgoal, subgoal_std)
        self._give_up_if_slow(pose, t, reached)
        self._choose(best, frontiers, candidates, pose, t, reached)
        self.frontiers, self.viewpoints = frontiers, candidates
        self._last_replan = t
        if self.goal is None:
            # explored only when no frontier is left at all (ones set aside for a while, unreachable or slow
            # just now, come back when their time is up), and was not at the replanning before either: the
            # viewpoints offered once no frontier is left (run.revisit_min_score, run.facade_viewpoint_score)
            # are made from what this one found
            if not detected and none_before and not candidates and t > 2 * self.run.step_s:
                return "explored"
            self.path = None
        else:
            self._plan_path(grid, pose, t)
        self.replan_ms.append(1000 * (time.perf_counter() - t0))
        failing_for = t - self._failing_since if self._failures else 0.0
        # stuck needs failures that outlast anything passing (a pedestrian mapped as a wall, set-asides coming back)
        return "stuck" if self._failures >= self.run.stuck_limit and failing_for >= self.control.stuck_min_s else None

    def command(self, pose: Pose2D) -> VelocityCommand | PathCommand:
        """Follow the path; at a reached viewpoint turn to face its sign; without a path turn in place to see more;
        wedged, back up; wedged again and again in one place, drive back along the track."""
        if self._retrace:
            return self._retrace_command(pose)
        if self._t < self._backoff_until:
            return self._backoff_command(pose)
        if self.path is None or self.goal is None:
            return VelocityCommand(0.0, self.control.recovery_omega)
        if self._reached_now and self.goal.yaw is not None:
            return VelocityCommand(0.0, self._turn_rate(_turn_to((self.goal.yaw, 1.0), pose)))
        if self._entry is not None:
            if math.dist(self._entry, (pose.x, pose.y)) > self._entry_tolerance_m:
                # straight to where the path begins first: a follower looking ahead along the path from a robot
                # touching a wall cuts the corner into that wall and stays blocked (no forward heading is free)
                return PathCommand(((pose.x, pose.y), self._entry))
            self._entry = None
        return PathCommand(tuple(self.path))

    # ------------------------------------------------------------ the steps of update

    def _reached(self, pose: Pose2D) -> bool:
        g = self.goal
        return g is not None and math.hypot(g.xy[0] - pose.x, g.xy[1] - pose.y) < self.control.goal_reached_m

    def _turning_to_face(self, pose: Pose2D, t: float) -> bool:
        """At a reached viewpoint, whether the robot still has to turn to face its sign (this step's frame was
        taken at this pose, so facing now means looked at); at most one full turn's time."""
        yaw = self.goal.yaw
        if yaw is None:
            return False
        if self._reached_at is None or self._reached_at[0] != self.goal:
            self._reached_at = (self.goal, t)
        err = abs(_turn_to((yaw, 1.0), pose))
        one_turn = 2 * math.pi / self.robot.omega_max + 2 * self.run.step_s
        return err > math.radians(self.control.face_tolerance_deg) and t - self._reached_at[1] <= one_turn

    def _back_off_if_wedged(self, grid: OccupancyGrid, pose: Pose2D, bumped: bool, t: float) -> None:
        """After control.backoff_after_bumps bumped steps in a row (goals set aside by bumps one after another),
        back up for control.backoff_s: the path follower only drives forward, so a robot touching the wall it
        faces stays blocked whichever goal it gets. With control.backoff_heading open, first turn to the map's
        most open line out, so that a robot pressed into a corner is not backed into its other wall."""
        c = self.control
        self._bumped_in_a_row = self._bumped_in_a_row + 1 if bumped else 0
        if c.backoff_after_bumps is None or self._bumped_in_a_row < c.backoff_after_bumps:
            return
        self._bumped_in_a_row, turn_s = 0, 0.0
        if self._retrace_if_wedged_again(pose, t):
            return
        self._backoff_way = (pose.yaw + math.pi, -1.0)
        if c.backoff_heading == "open":
            self._backoff_way = self._way_out(grid, pose)
            turn = abs(_turn_to(self._backoff_way, pose))
            turn_s = math.ceil(turn / self.robot.omega_max / self.run.step_s) * self.run.step_s
        self._backoff_turn_until = t + turn_s
        self._backoff_until = t + turn_s + c.backoff_s
        self.backoffs += 1

    def _way_out(self, grid: OccupancyGrid, pose: Pose2D) -> tuple[float, float]:
        """The heading whose straight line, as long as the back-off drives, crosses no mapped wall and ends
        farthest from one, with its neighbours within 20 deg as good (a heading at the edge of the open sector
        grazes the wall); among those nearly as good, the one needing least turning; +1 to drive it forwards,
        -1 backwards. (The least clearance along the line would not do: the wall being touched makes it the
        same for every heading.)"""
        headings = np.radians(np.arange(0.0, 360.0, 10.0))
        ends = grid.clearance_after((pose.x, pose.y), headings, self.control.backoff_speed * self.control.backoff_s)
        open_m = np.min([np.roll(ends, k) for k in range(-2, 3)], axis=0)
        ways = [(float(h), 1.0) for h in headings] + [(float(h), -1.0) for h in headings]
        turns = np.array([abs(_turn_to(w, pose)) for w in ways])
        near_best = np.concatenate([open_m, open_m]) >= 0.9 * float(open_m.max())
        return ways[int(np.argmin(np.where(near_best, turns, np.inf)))]

    def _note_track(self, pose: Pose2D) -> None:
        if not self._track or math.dist(self._track[-1], (pose.x, pose.y)) >= TRACK_SPACING_M:
            self._track.append((pose.x, pose.y))

    def _retrace_if_wedged_again(self, pose: Pose2D, t: float) -> bool:
        """With control.retrace_after_backoffs: wedged that often lately within 1 m, start driving back along
        the track (backing off along the map's open line leads back into the pocket whose neck the map closes
        or draws off); True if it started."""
        c, here = self.control, (pose.x, pose.y)
        if c.retrace_after_backoffs is None:
            return False
        recent = [w for w in self._wedged_at if t - w[0] <= c.retrace_window_s and math.dist(w[1:], here) <= 1.0]
        self._wedged_at = [*recent, (t, *here)]
        if len(self._wedged_at) < c.retrace_after_backoffs:
            return False
        way, kept = self._way_back(here)
        if not way:
            return False
        while len(self._track) > kept:  # driven back over: the track ends where the way back does
            self._track.pop()
        self._retrace, self._wedged_at = way, []
        length = sum(math.dist(a, b) for a, b in zip([here, *way], way))
        turns = len(way) * math.pi / self.robot.omega_max  # at most a half turn at each point, a generous bound
        self._retrace_until = t + 2 * length / c.backoff_speed + turns
        self.retraces += 1
        return True

    def _way_back(self, here: tuple[float, float]) -> tuple[list[tuple[float, float]], int]:
        """The track from ``here`` back to where the robot was control.retrace_m of driving ago, its loops cut
        out (the back-and-forth of being wedged): each point was free for the robot's body. With it, how many
        track points lead up to the way's end (the track as it will be once the way is driven)."""
        track = list(self._track)
        way, driven, kept = [here], [0.0], len(track)
        for k in range(len(track) - 1, -1, -1):
            p, kept = track[k], k + 1  # once the way is driven the robot is back at p (or within LOOP_M of it)
            if math.dist(p, way[-1]) < LOOP_M:
                continue
            loop = next((j for j in range(len(way) - 1) if math.dist(p, way[j]) < LOOP_M), None)
            if loop is not None:
                del way[loop + 1 :], driven[loop + 1 :]
                continue
            driven.append(driven[-1] + math.dist(way[-1], p))
            way.append(p)
            if driven[-1] >= self.control.retrace_m:
                break
        return way[1:], kept

    def _retracing(self, pose: Pose2D, t: float) -> bool:
        """Whether a retrace is under way: points reached are passed; done at the last one or when its time is
        up, and the goal's path is planned again from where it ends."""
        while self._retrace and math.dist(self._retrace[0], (pose.x, pose.y)) < LOOP_M:
            self._retrace.pop(0)
        if self._retrace and t >= self._retrace_until:
            self._retrace = []
        if not self._retrace and self._retrace_until is not None:  # just ended
            self._retrace_until, self.path = None, None
        return bool(self._retrace)

    def _retrace_command(self, pose: Pose2D) -> VelocityCommand:
        """Turn in place to the next point of the way back, then drive straight to it (no corner cut)."""
        x, y = self._retrace[0]
        err = _turn_to((math.atan2(y - pose.y, x - pose.x), 1.0), pose)
        omega = self._turn_rate(err)
        if abs(err) > math.radians(10):
            return VelocityCommand(0.0, omega)
        v = min(self.control.backoff_speed, math.dist((x, y), (pose.x, pose.y)) / self.run.step_s)
        return VelocityCommand(v, omega)

    def _turn_rate(self, err: float) -> float:
        """The turn rate (rad/s) that closes a heading error of ``err`` (rad) in one step, at most omega_max."""
        return float(np.clip(err / self.run.step_s, -self.robot.omega_max, self.robot.omega_max))

    def _backoff_command(self, pose: Pose2D) -> VelocityCommand:
        direction = self._backoff_way[1]
        omega = self._turn_rate(_turn_to(self._backoff_way, pose))
        if self._t < self._backoff_turn_until:
            return VelocityCommand(0.0, omega)
        if self.control.backoff_heading == "reverse":
            omega = 0.0
        return VelocityCommand(direction * self.control.backoff_speed, omega)

    def _count_bumps(self, bumped: bool, reached: bool, t: float) -> None:
        if not (bumped and self.goal is not None and not reached):
            self._bumps = 0
            return
        self._bumps += 1
        if self._bumps >= self.control.bump_limit:  # blocked on the way: try elsewhere for a while
            self.set_aside.append(SetAside(self.goal.xy, t + self.control.bump_set_aside_s))
            self.goal, self.path, self._bumps = None, None, 0

    def _is_set_aside(self, xy: tuple[float, float], t: float) -> bool:
        r = self.control.set_aside_radius_m
        return any(math.hypot(xy[0] - s.xy[0], xy[1] - s.xy[1]) < r and t < s.until for s in self.set_aside)

    def _give_up(self, t: float) -> None:
        """Set the goal aside for a while; a viewpoint is retired."""
        self.set_aside.append(SetAside(self.goal.xy, t + self.control.give_up_set_aside_s))
        if self.goal.kind == "viewpoint" and self.goal.ref is not None:
            self.visited.add(self.goal.ref)
        self.goal = None

    def _give_up_if_slow(self, pose: Pose2D, t: float, reached: bool) -> None:
        if self.goal is None or reached:
            return
        c = self.control
        allowed = max(c.goal_timeout_min_s, c.goal_timeout_factor * self._goal_d0 / self.robot.v_max)
        if t - self._goal_started > allowed:
            self._give_up(t)

    def _choose(
        self,
        best: Goal | None,
        frontiers: Sequence[Frontier],
        viewpoints: Sequence[Viewpoint],
        pose: Pose2D,
        t: float,
        reached: bool,
    ) -> None:
        """Commit to the current goal unless ``best`` beats it by the switch margin plus the progress made."""
        here = (pose.x, pose.y)
        g = self.goal
        if g is not None and not reached and best is not None:
            valid = (g.kind == "viewpoint" and any(v.instance_id == g.ref for v in viewpoints)) or (
                g.kind == "frontier" and any(math.dist(f.xy, g.xy) < self.control.goal_kept_m for f in frontiers)
            )
            progress = self.planner.progress_utility(self._goal_d0 - math.dist(here, g.xy))
            if valid and best.utility <= g.utility + progress + self.run.switch_margin:
                return
        self.goal = best
        if best is not None:
            self._goal_started, self._goal_d0 = t, math.dist(here, best.xy)

    def _plan_path(self, grid: OccupancyGrid, pose: Pose2D, t: float) -> None:
        start, tight = (pose.x, pose.y), self.control.tight_margin_m
        self.path = self.path_planner.plan(grid, start, self.goal.xy, self.path_radius)
        if self.path is None and tight is not None and self.robot.radius_m + tight < self.path_radius:
            # a passage the safety margin closes (narrow, or walls mapped noisily into it) is still a way
            self.tight_paths += 1
            self.path = self.path_planner.plan(grid, start, self.goal.xy, self.robot.radius_m + tight)
        self.goals_log.append((t, self.goal.kind, self.goal.xy[0], self.goal.xy[1], self.goal.ref))
        # a path begun more than a cell away: the planner moved its start off a robot too near a wall
        self._entry_tolerance_m = 1.5 * grid.resolution
        far = self.path is not None and math.dist(self.path[0], start) > self._entry_tolerance_m
        self._entry = self.path[0] if far else None
        if self.path is None:
            if self._failures == 0:
                self._failing_since = t
            self._failures += 1
            self._give_up(t)  # unreachable now
        else:
            self._failures = 0


def _turn_to(way: tuple[float, float], pose: Pose2D) -> float:
    """The turn (rad, -pi..pi) that points the robot's front (+1) or back (-1) along the way's heading (the
    direction of travel)."""
    heading, direction = way
    facing = pose.yaw if direction > 0 else pose.yaw + math.pi
    return (heading - facing + math.pi) % (2 * math.pi) - math.pi
