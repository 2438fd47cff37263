"""``replay``: a recorded ROS bag played through the agent, open loop.

Reads ROS 2 bags (a bare ``.mcap`` or ``.db3`` file, or a rosbag2 folder) and
ROS 1 ``.bag`` files through ``rosbags``, streaming: messages are read in time
order and only the few needed to assemble the next frame are held, so memory
does not grow with the bag.
"""

from __future__ import annotations

import bisect
import csv
import json
import logging
import math
from collections import deque
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field

from sigframe import hookimpl
from sigframe.components import Environment
from sigframe.errors import InputError
from sigframe.registry import Params
from sigframe.ros import messages as m
from sigframe.truth import ShopTruth, SignTruth, WorldTruth, truth_from_dict
from sigframe.types import Observation, PathCommand, Pose2D, RobotSpec, VelocityCommand

log = logging.getLogger(__name__)


class ExtrinsicParams(Params):
    """A sensor's pose on the base: metres and degrees (used when the bag has no /tf_static for it)."""

    x: float = Field(0.0, ge=-10, le=10)
    y: float = Field(0.0, ge=-10, le=10)
    z: float = Field(0.0, ge=-10, le=10)
    roll_deg: float = Field(0.0, ge=-180, le=180)
    pitch_deg: float = Field(0.0, ge=-180, le=180)
    yaw_deg: float = Field(0.0, ge=-180, le=180)
    optical: bool = Field(True, description="the sensor frame follows the camera optical convention (z forward)")

    def matrix(self) -> np.ndarray:
        import cv2

        r = np.radians([self.roll_deg, self.pitch_deg, self.yaw_deg])
        rx, _ = cv2.Rodrigues(np.array([r[0], 0.0, 0.0]))
        ry, _ = cv2.Rodrigues(np.array([0.0, r[1], 0.0]))
        rz, _ = cv2.Rodrigues(np.array([0.0, 0.0, r[2]]))
        R = rz @ ry @ rx
        if self.optical:  # body (x forward, z up) to optical (x right, y down, z forward)
            R = R @ np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, (self.x, self.y, self.z)
        return T


class ReplayRobotParams(Params):
    """What a bag does not say about the robot that recorded it."""

    radius_m: float = Field(0.3, gt=0, le=2, description="footprint radius (planning only)")
    v_max: float = Field(0.8, gt=0, le=5, description="top speed (goal time-outs)")
    omega_max: float = Field(1.0, gt=0, le=10, description="top turn rate")


class Frame:
    """One synchronised frame assembled from the bag: raw messages, decoded on demand."""

    __slots__ = ("color", "depth", "points", "pose", "t")

    def __init__(self, t, color, depth, points, pose) -> None:
        self.t, self.color, self.depth, self.points, self.pose = t, color, depth, points, pose


class ReplayEnvironment(Environment):
    """A recorded ROS bag as the robot's senses, played open loop (the robot moves as recorded).

    Each observation is a colour frame with the depth image nearest to it
    (within ``sync_tolerance_s``, else the frame is dropped and counted), the
    LiDAR scan nearest to it (within ``scan_tolerance_s``, else none), and the
    base pose from odometry (interpolated to the frame's time) or from /tf.
    Extrinsics come from /tf_static, or from ``base_T_camera`` / ``base_T_lidar``.
    ``step`` ignores the command (it is logged) and returns the first frame at
    least ``dt`` later. Times are the bag's log times, from its first message.
    The venue map comes from the config's ``venue`` section. Ground truth for
    scoring, when given: ``truth`` (the sidecar ``--record`` writes) or
    ``labels`` (a CSV of shop names and sign positions in the odometry frame).
    """

    name: ClassVar[str] = "replay"

    class Params(Params):
        path: Path = Field(description="the bag: .mcap or .db3 file, rosbag2 folder, or ROS 1 .bag")
        topics: m.TopicMap = Field(default_factory=m.TopicMap)
        frames: m.FrameNames = Field(default_factory=m.FrameNames)
        pose_source: Literal["odom", "tf"] = Field("odom", description="odometry topic, or /tf odom -> base")
        sync_tolerance_s: float = Field(0.05, gt=0, le=1, description="depth within this of its colour frame")
        scan_tolerance_s: float = Field(0.1, gt=0, le=2, description="LiDAR scan within this of the colour frame")
        pose_tolerance_s: float = Field(0.5, gt=0, le=10, description="a pose within this of the frame")
        base_T_camera: ExtrinsicParams | None = Field(None, description="camera on the base, if not in /tf_static")
        base_T_lidar: ExtrinsicParams | None = Field(None, description="LiDAR on the base, if not in /tf_static")
        robot: ReplayRobotParams = Field(default_factory=ReplayRobotParams)
        truth: Path | None = Field(None, description="truth sidecar of a recorded episode (FILE.truth.json)")
        labels: Path | None = Field(None, description="CSV name,x,y[,z]: where each shop's sign is (odometry frame)")

    def __init__(self, params: Params | None = None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        self.counts = {
            "frames": 0,
            "dropped_no_depth": 0,
            "dropped_no_pose": 0,
            "no_scan": 0,
            "skipped": 0,
            "commands": 0,
        }
        self._reader = None
        self._open()

    # ------------------------------------------------------------ opening

    def _open(self) -> None:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore

        p = self.params
        path = Path(p.path)
        if not path.exists():
            raise InputError(f"environment.params.path: {path} does not exist")
        try:
            self._reader = AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
            self._reader.open()
        except Exception as err:  # rosbags raises many kinds for a bad file
            raise InputError(
                f"environment.params.path: {path} is not a readable ROS bag ({type(err).__name__}: {err})"
            ) from None
        by_topic = {c.topic: c for c in self._reader.connections}
        t = p.topics
        needed = {
            "color": t.color,
            "depth": t.depth,
            "camera_info": t.camera_info,
            "points": t.points,
            "pose": t.odom if p.pose_source == "odom" else t.tf,
        }
        missing = [f"{role} ({topic})" for role, topic in needed.items() if topic not in by_topic]
        if missing:
            have = ", ".join(f"{c.topic} [{c.msgtype}]" for c in self._reader.connections) or "none"
            raise InputError(
                f"{path}: no topic for {', '.join(missing)}; the bag has: {have} (set environment.params.topics.<role>)"
            )
        self._conn = {role: by_topic[topic] for role, topic in needed.items()}
        kinds = {
            "color": (m.IMAGE, m.COMPRESSED_IMAGE),
            "depth": (m.IMAGE,),
            "camera_info": (m.CAMERA_INFO,),
            "points": (m.POINT_CLOUD2,),
            "pose": (m.ODOMETRY,) if p.pose_source == "odom" else (m.TF_MESSAGE,),
        }
        for role, conn in self._conn.items():
            if conn.msgtype not in kinds[role]:
                raise InputError(
                    f"{path}: {conn.topic} ({role}) is {conn.msgtype}, expected {' or '.join(kinds[role])}"
                )
        self._intrinsics = m.read_intrinsics(self._first(self._conn["camera_info"]))
        self._base_T_camera, self._base_T_lidar = self._extrinsics(by_topic.get(t.tf_static))
        self.t0: float | None = None

    def _first(self, conn):
        for c, _, raw in self._reader.messages(connections=[conn]):
            return self._reader.deserialize(raw, c.msgtype)
        raise InputError(f"{self.params.path}: {conn.topic} has no messages")

    def _extrinsics(self, static_conn) -> tuple[np.ndarray, np.ndarray]:
        p, f = self.params, self.params.frames
        edges: dict[str, tuple[str, np.ndarray]] = {}
        if static_conn is not None:
            for c, _, raw in self._reader.messages(connections=[static_conn]):
                for _, parent, child, T in m.read_transforms(self._reader.deserialize(raw, c.msgtype)):
                    edges[child] = (parent, T)

        def chain(frame: str, override, what: str) -> np.ndarray:
            if override is not None:
                return override.matrix()
            T, at = np.eye(4), frame
            for _ in range(32):
                if at == f.base:
                    return T
                if at not in edges:
                    break
                parent, parent_T_at = edges[at]
                T, at = parent_T_at @ T, parent
            raise InputError(
                f"{p.path}: no /tf_static chain from {f.base} to {frame} ({what}); known frames: "
                f"{', '.join(sorted(edges)) or 'none'} (set environment.params.frames or {what})"
            )

        return (chain(f.camera, p.base_T_camera, "base_T_camera"), chain(f.lidar, p.base_T_lidar, "base_T_lidar"))

    # ------------------------------------------------------------ the frame stream

    def _stream(self):
        """(role, log time s, connection, raw bytes) in time order."""
        roles = {c.id: r for r, c in self._conn.items() if r != "camera_info"}
        conns = [c for r, c in self._conn.items() if r != "camera_info"]
        try:
            for c, ns, raw in self._reader.messages(connections=conns):
                yield roles[c.id], ns * 1e-9, c, raw
        except Exception as err:  # a truncated or damaged bag ends the stream, logged
            self.counts["read_error"] = f"{type(err).__name__}: {err}"
            log.warning("%s: reading stopped (%s: %s); the replay ends here", self.params.path, type(err).__name__, err)

    def _frames(self):
        """Synchronised frames, in time order, holding only a few seconds of messages."""
        p = self.params
        horizon = max(p.sync_tolerance_s, p.scan_tolerance_s, p.pose_tolerance_s)
        buffers: dict[str, deque] = {r: deque() for r in ("color", "depth", "points")}
        poses: deque[tuple[float, Pose2D]] = deque()
        for role, t, conn, raw in self._stream():
            if self.t0 is None:
                self.t0 = t
            if role == "pose":
                poses.extend(self._poses(conn, raw, t))
            else:
                buffers[role].append((t, conn, raw))
            # a colour frame is complete once the stream is a horizon past it
            while buffers["color"] and t - buffers["color"][0][0] > horizon:
                frame = self._assemble(buffers["color"].popleft(), buffers, poses)
                if frame is not None:
                    yield frame
            self._trim(buffers, poses, t - 2 * horizon - 1.0)
        while buffers["color"]:
            frame = self._assemble(buffers["color"].popleft(), buffers, poses)
            if frame is not None:
                yield frame

    def _poses(self, conn, raw, t) -> list[tuple[float, Pose2D]]:
        msg = self._reader.deserialize(raw, conn.msgtype)
        if conn.msgtype == m.ODOMETRY:
            return [(t, m.read_odometry(msg)[1])]
        f, out = self.params.frames, []
        for _, parent, child, T in m.read_transforms(msg):
            if parent == f.odom and child == f.base:
                out.append((t, Pose2D(T[0, 3], T[1, 3], math.atan2(T[1, 0], T[0, 0]))))
        return out

    @staticmethod
    def _trim(buffers, poses, before: float) -> None:
        for role in ("depth", "points"):
            while buffers[role] and buffers[role][0][0] < before:
                buffers[role].popleft()
        while len(poses) > 2 and poses[1][0] < before:
            poses.popleft()

    def _assemble(self, color, buffers, poses) -> Frame | None:
        p = self.params
        tc = color[0]
        depth = _nearest(buffers["depth"], tc, p.sync_tolerance_s)
        if depth is None:
            self.counts["dropped_no_depth"] += 1
            return None
        pose = _interpolate(poses, tc, p.pose_tolerance_s)
        if pose is None:
            self.counts["dropped_no_pose"] += 1
            return None
        points = _nearest(buffers["points"], tc, p.scan_tolerance_s)
        if points is None:
            self.counts["no_scan"] += 1
        return Frame(tc, color, depth, points, pose)

    # ------------------------------------------------------------ Environment

    def reset(self, seed: int = 0) -> Observation:
        self._frame_iter = self._frames()
        self._current = next(self._frame_iter, None)
        if self._current is None:
            self._fail_empty()
        self._exhausted = False
        return self._observe(self._current)

    def _fail_empty(self) -> None:
        c = self.counts
        raise InputError(
            f"{self.params.path}: no usable frame: {c['dropped_no_depth']} colour frames had no depth within "
            f"{self.params.sync_tolerance_s} s and {c['dropped_no_pose']} no pose within "
            f"{self.params.pose_tolerance_s} s (are the streams synchronised? see sync_tolerance_s, pose_tolerance_s)"
        )

    def step(self, command: VelocityCommand | PathCommand, dt: float) -> Observation:
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.counts["commands"] += 1  # open loop: the robot moved as recorded
        target = self._current.t + dt - 1e-6
        for frame in self._frame_iter:
            if frame.t >= target:
                self._current = frame
                return self._observe(frame)
            self.counts["skipped"] += 1
        self._exhausted = True
        return self._observe(self._current, new=False)

    def exhausted(self) -> bool:
        return self._exhausted

    def _observe(self, frame: Frame, new: bool = True) -> Observation:
        reader, topics = self._reader, self.params.topics
        self.counts["frames"] += new
        color_conn, depth_conn = frame.color[1], frame.depth[1]
        rgb = m.read_color(reader.deserialize(frame.color[2], color_conn.msgtype), color_conn.msgtype, topics.color)
        depth = m.read_depth(reader.deserialize(frame.depth[2], depth_conn.msgtype), topics.depth)
        if depth.shape != rgb.shape[:2]:
            raise InputError(f"{topics.depth}: depth {depth.shape} is not aligned to colour {rgb.shape[:2]}")
        points = None
        if frame.points is not None:
            points = m.read_points(reader.deserialize(frame.points[2], frame.points[1].msgtype), topics.points)
        base = frame.pose.matrix()
        return Observation(
            frame.t - self.t0,
            frame.pose,
            rgb,
            depth,
            self._intrinsics,
            base @ self._base_T_camera,
            points,
            base @ self._base_T_lidar,
            meta={"bumped": False, "bag_time_s": frame.t},
        )

    @property
    def time(self) -> float:
        return self._current.t - self.t0 if self.t0 is not None and getattr(self, "_current", None) else 0.0

    def venue_map(self):
        raise InputError(
            "environment replay has no venue map of its own: give the config a `venue` section "
            "(an image, a venue JSON or an OSM file of the mall)"
        )

    def robot_spec(self) -> RobotSpec:
        r = self.params.robot
        return RobotSpec(r.radius_m, r.v_max, r.omega_max, self._intrinsics, self._base_T_camera, self._base_T_lidar)

    def ground_truth(self):
        p = self.params
        if p.truth is None and p.labels is None:
            return None
        return _ReplayTruth(self, p.truth, p.labels)

    def episode_metrics(self) -> dict:
        return {"replay": dict(self.counts)}

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()
            self._reader = None


class _ReplayTruth:
    """Truth for scoring a replay: the recorded sidecar (world and true trajectory) or a labels file."""

    def __init__(self, env: ReplayEnvironment, sidecar: Path | None, labels: Path | None) -> None:
        self.env = env
        self._times: list[float] = []
        self._poses: list[Pose2D] = []
        if sidecar is not None:
            try:
                doc = json.loads(Path(sidecar).read_text(encoding="utf-8"))
            except (OSError, ValueError) as err:
                raise InputError(f"environment.params.truth: {sidecar}: {err}") from None
            self._world = truth_from_dict(doc.get("world", {}), str(sidecar))
            for t, x, y, yaw in doc.get("true_trajectory") or []:
                self._times.append(float(t))
                self._poses.append(Pose2D(x, y, yaw))
        else:
            self._world = read_labels(Path(labels))

    def truth(self) -> WorldTruth:
        return self._world

    def true_pose(self) -> Pose2D:
        t = self.env.time
        if not self._times:
            return self.env._current.pose  # labels only: the recorded pose is the best truth there is
        k = min(max(bisect.bisect_left(self._times, t - 1e-6), 0), len(self._times) - 1)
        return self._poses[k]


def read_labels(path: Path) -> WorldTruth:
    """Shops and sign positions (CSV ``name,x,y[,z]``, odometry frame) as a world truth with no floor plan."""
    try:
        with open(path, encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as err:
        raise InputError(f"environment.params.labels: {path}: {err}") from None
    if not rows or not {"name", "x", "y"} <= set(rows[0]):
        raise InputError(f"environment.params.labels: {path}: needs a header with name,x,y[,z] and one row per shop")
    shops, signs = [], []
    for k, row in enumerate(rows, start=2):
        try:
            x, y, z = float(row["x"]), float(row["y"]), float(row.get("z") or 2.5)
        except ValueError:
            raise InputError(f"{path}:{k}: x, y (and z) must be numbers, got {row}") from None
        sid = f"label{k - 1}"
        shops.append(ShopTruth(sid, row["name"], ((x, y),), ((x, y), (x, y)), (f"{sid}/sign",)))
        signs.append(SignTruth(f"{sid}/sign", row["name"], sid, True, (x, y, z), (0.0, 0.0), 1.0, 0.5, "label"))
    return WorldTruth(f"labels {path.name}", (), (), (), tuple(shops), tuple(signs))


def _nearest(buffer, t: float, tolerance: float):
    best = min(buffer, key=lambda item: abs(item[0] - t), default=None)
    return best if best is not None and abs(best[0] - t) <= tolerance else None


def _interpolate(poses, t: float, tolerance: float) -> Pose2D | None:
    before = [(tp, p) for tp, p in poses if tp <= t]
    after = [(tp, p) for tp, p in poses if tp > t]
    if before and after:
        (ta, a), (tb, b) = before[-1], after[0]
        if tb - ta <= 2 * tolerance:
            w = (t - ta) / (tb - ta) if tb > ta else 0.0
            dyaw = (b.yaw - a.yaw + math.pi) % (2 * math.pi) - math.pi
            return Pose2D(a.x + w * (b.x - a.x), a.y + w * (b.y - a.y), a.yaw + w * dyaw)
    near = [(abs(tp - t), p) for tp, p in poses if abs(tp - t) <= tolerance]
    return min(near, key=lambda item: item[0])[1] if near else None


@hookimpl
def sigframe_register_components(registry) -> None:
    registry.add(ReplayEnvironment)
