"""``sim-mall``: the embedded simulated mall (MuJoCo), the default environment.

Worlds come from an OpenStreetMap indoor level, from the paper's two venues
(laid out from their venue maps at the paper's scale, then warped so the maps
are non-metric drawings of them), or from a seeded procedural generator.
"""

from __future__ import annotations

import csv
import dataclasses
import logging
import math
from functools import cached_property
from pathlib import Path
from typing import ClassVar, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from sigframe import hookimpl
from sigframe.components import Environment
from sigframe.errors import InputError
from sigframe.registry import Params
from sigframe.truth import WorldTruth
from sigframe.types import Observation, PathCommand, Pose2D, RobotSpec, VelocityCommand
from sigframe.venue.model import VenueMap

log = logging.getLogger(__name__)

DATA = Path(__file__).parent / "data"
PAPER_SCALES = {"scene1": 0.30, "scene2": 0.09}  # metres per venue-map pixel


class WorldParams(Params):
    source: Literal["scene1", "scene2", "osm", "procedural"] = Field(
        "scene2", description="the paper's venues, an OSM indoor level, or a procedural mall"
    )
    layout: Literal["mall", "landmarks-only"] = Field(
        "mall",
        description="scene1/scene2: 'mall', the landmarks among shops off the venue map lining every corridor, "
        "with side wings and atria; 'landmarks-only', each landmark a free-standing island at a junction (the first "
        "worlds, for comparison)",
    )
    osm_path: Path | None = Field(None, description="OSM indoor GeoJSON (source=osm)")
    osm_level: str = Field("0", description="OSM level (source=osm)")
    shops: int = Field(16, ge=1, le=500, description="number of shops (source=procedural)")
    shop_names: list[str] | None = Field(
        None, description="the shops' names, as many as `shops` (source=procedural; default: seeded generated names)"
    )
    seed: int = Field(0, ge=0, le=2**32 - 1, description="seed of the world: layout, sign styles, pedestrians")
    sign_images: Path | None = Field(
        None, description="folder of sign images named after shops (or with a names.csv file,name)"
    )
    distractor_rate: float = Field(0.6, ge=0, le=1, description="share of shopfronts with promo text")
    pedestrians: int = Field(8, ge=0, le=500, description="people walking back and forth on corridors")

    @field_validator("osm_level", mode="before")
    @classmethod
    def _level_text(cls, v):
        return str(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v

    @model_validator(mode="after")
    def _names_fit_the_shops(self):
        if self.shop_names is not None:
            names = [" ".join(n.split()) for n in self.shop_names]
            if len(names) != self.shops:
                raise ValueError(f"shop_names has {len(names)} names for shops={self.shops}")
            if not all(names) or len(set(names)) != len(names):
                raise ValueError("shop_names must be distinct and not blank")
        return self


class CameraParams(Params):
    width: int = Field(640, ge=32, le=4096)
    height: int = Field(480, ge=32, le=4096)
    hfov_deg: float = Field(70.5, gt=10, lt=170, description="Table I FOV")
    height_m: float = Field(1.1, gt=0.1, le=3, description="camera height on the robot")
    pitch_deg: float = Field(12.0, ge=-45, le=45, description="upward tilt: shop signs hang 2-4 m high")
    depth_min_m: float = Field(0.3, ge=0, le=5, description="RealSense D455 minimum range")
    depth_max_m: float = Field(20.0, gt=0, le=100)
    depth_noise: bool = Field(True, description="D455-like noise: sigma = 0.005 z^2 (2% at 4 m)")
    exposure: float = Field(1.0, gt=0, le=10, description="gain on the image; > 1 over-exposes bright signs")
    motion_blur: bool = Field(False, description="blur along the image x axis while turning")
    dropout_rate: float = Field(0.0, ge=0, le=1, description="probability that a frame is lost")


class LidarParams(Params):
    channels: int = Field(16, ge=1, le=256, description="vertical channels (OS0-128 has 128)")
    azimuth_steps: int = Field(512, ge=8, le=8192)
    vfov_deg: float = Field(90.0, ge=0, le=180, description="OS0: 90 deg")
    max_range_m: float = Field(50.0, gt=0, le=300)
    height_m: float = Field(0.9, gt=0, le=3)
    range_noise_m: float = Field(0.015, ge=0, le=1, description="OS0 range precision")
    dropout_rate: float = Field(0.0, ge=0, le=1, description="probability that a scan is lost")


class RobotParams(Params):
    radius_m: float = Field(0.3, gt=0, le=2, description="Scout-mini footprint radius")
    v_max: float = Field(0.8, gt=0, le=5, description="Table I v_linear (m/s)")
    omega_max: float = Field(1.0, gt=0, le=10, description="angular speed limit (rad/s)")
    start: tuple[float, float, float] | None = Field(None, description="x, y, yaw; none: the plan's start")
    start_choice: int = Field(
        0,
        ge=0,
        le=1000,
        description="0: the open spot nearest the centre; k > 0: the k-th alternative start, far from it",
    )
    odom_drift: float = Field(0.0, ge=0, le=1, description="odometry noise, metres per metre travelled")


class VenueMapParams(Params):
    source: Literal["paper", "generated"] = Field(
        "paper", description="paper: the real venue map of scene1/scene2; generated: a distorted drawing"
    )
    rotation_deg: float = Field(20.0, ge=0, le=180)
    warp: float = Field(0.06, ge=0, le=1, description="smooth warp, fraction of the venue extent")
    jitter_px: float = Field(4.0, ge=0, le=200)
    drop_rate: float = Field(0.0, ge=0, le=1)
    extra_labels: int = Field(0, ge=0, le=1000)
    landmark_count: int | None = Field(
        None,
        ge=1,
        le=1000,
        description="the map shows this many of the world's shops, chosen by world.seed and "
        "spread over the venue (farthest-point sampling); the others stay in the world with their names and signs "
        "(null: every shop)",
    )


class SimMall(Environment):
    """Simulated mall with signage for Algorithm 1 (paper Sec. V-A set-up, simulated).

    RGB-D camera like the RealSense D455 (640x480, Table I FOV 70.5 deg, depth
    0.3-20 m with noise), a 3D LiDAR like the OS0-128 (channels configurable),
    a differential-drive base limited to Table I v_linear = 0.8 m/s, pedestrians,
    open-world signs and distractor text, and a non-metric venue map.
    """

    name: ClassVar[str] = "sim-mall"

    class Params(Params):
        world: WorldParams = Field(default_factory=WorldParams)
        camera: CameraParams = Field(default_factory=CameraParams)
        lidar: LidarParams = Field(default_factory=LidarParams)
        robot: RobotParams = Field(default_factory=RobotParams)
        venue_map: VenueMapParams = Field(default_factory=VenueMapParams)
        control_dt: float = Field(0.05, gt=0, le=0.5, description="integration step of the base (s)")

    def __init__(self, params: Params | None = None, *, robot=None) -> None:
        super().__init__(params, robot=robot)
        self._t = 0.0
        self._pose = Pose2D(0.0, 0.0, 0.0)
        self._odom = self._pose
        self._rng = np.random.default_rng(0)
        self._last_seg: np.ndarray | None = None
        self._omega = 0.0

    # ------------------------------------------------------------ building

    @cached_property
    def plan(self):
        from .floorplan import floorplan_from_anchors, floorplan_from_osm, mall_from_anchors, procedural_floorplan

        w = self.params.world
        if w.source == "osm":
            if w.osm_path is None:
                raise InputError("environment.params.world.osm_path: required when world.source is 'osm'")
            from sigframe.venue.osm import read_indoor_level

            return floorplan_from_osm(read_indoor_level(w.osm_path, w.osm_level))
        if w.source == "procedural":
            return procedural_floorplan(w.seed, w.shops, names=w.shop_names)
        paper = self._paper_venue
        rng = np.random.default_rng(w.seed)
        px = np.array([lm.position for lm in paper.landmarks])
        anchors = np.stack([px[:, 0], -px[:, 1]], axis=1) * PAPER_SCALES[w.source]
        anchors -= anchors.mean(axis=0)
        # the real map is a non-metric drawing of this world: a smooth warp
        extent = float(np.ptp(anchors, axis=0).max())
        centres = rng.uniform(-0.5, 0.5, (3, 2)) * extent
        amps = rng.normal(0, 0.04 * extent, (3, 2))
        d2 = np.sum((anchors[:, None] - centres[None]) ** 2, axis=2)
        anchors = anchors + np.exp(-d2 / (2 * (0.4 * extent) ** 2)) @ amps
        names = [lm.name for lm in paper.landmarks]
        if w.layout == "landmarks-only":
            return floorplan_from_anchors(w.source, names, anchors)
        return mall_from_anchors(w.source, names, anchors, w.seed)

    @cached_property
    def _paper_venue(self) -> VenueMap:
        return VenueMap.read_json(DATA / f"{self.params.world.source}.venue.json")

    @cached_property
    def world(self):
        from .world import MallWorld, SensorSpec

        p = self.params
        sensors = SensorSpec(
            width=p.camera.width,
            height=p.camera.height,
            hfov_deg=p.camera.hfov_deg,
            camera_height=p.camera.height_m,
            camera_pitch_deg=p.camera.pitch_deg,
            lidar_height=p.lidar.height_m,
            lidar_channels=p.lidar.channels,
            lidar_azimuth_steps=p.lidar.azimuth_steps,
            lidar_vfov_deg=p.lidar.vfov_deg,
            lidar_max_range=p.lidar.max_range_m,
        )
        return MallWorld(
            self.plan,
            seed=p.world.seed,
            sensors=sensors,
            n_pedestrians=p.world.pedestrians,
            sign_images=self._sign_images(),
            distractor_rate=p.world.distractor_rate,
            robot_radius=p.robot.radius_m,
        )

    def _sign_images(self) -> dict[str, Path] | None:
        folder = self.params.world.sign_images
        if folder is None:
            return None
        if not folder.is_dir():
            raise InputError(f"environment.params.world.sign_images: {folder} is not a folder")
        mapping: dict[str, Path] = {}
        names_csv = folder / "names.csv"
        if names_csv.exists():
            with names_csv.open(encoding="utf-8") as fh:
                for row in csv.DictReader(fh):
                    if not {"file", "name"} <= set(row):
                        raise InputError(f"{names_csv}: needs columns file,name")
                    mapping[row["name"]] = folder / row["file"]
        else:
            for f in folder.iterdir():
                if f.suffix.lower() in (".png", ".jpg", ".jpeg", ".webp"):
                    mapping[f.stem] = f
        shop_names = {s.name for s in self.plan.shops}
        for name, path in mapping.items():
            if not path.exists():
                raise InputError(f"{path}: sign image for {name!r} (listed in {names_csv.name}) does not exist")
            if name not in shop_names:
                log.warning("sign image %s names no shop of this world (%r)", path, name)
        return mapping

    # ------------------------------------------------------------ Environment

    def start_pose(self) -> Pose2D:
        start = self.params.robot.start
        if start is not None:
            pose = Pose2D(*start)
            gap = self.world.clearance(pose.x, pose.y)
            if gap < self.params.robot.radius_m:
                where = "in a wall or outside the walkable space" if gap < 0 else f"{gap:.2f} m from a wall"
                raise InputError(
                    f"environment.params.robot.start: ({pose.x:g}, {pose.y:g}) is {where}; "
                    f"the robot needs {self.params.robot.radius_m} m of clearance"
                )
            return pose
        # the most open spot near the walkable space's centroid, facing along the corridor
        walk = self.plan.walkable
        c = walk.representative_point() if not walk.contains(walk.centroid) else walk.centroid
        best, best_score = None, -math.inf
        for r in np.linspace(0, 30, 31):
            for a in np.linspace(0, 2 * math.pi, 16, endpoint=False):
                x, y = c.x + r * math.cos(a), c.y + r * math.sin(a)
                gap = self.world.clearance(x, y)
                score = min(gap, 2.5) - 0.05 * r
                if gap > self.params.robot.radius_m + 0.5 and score > best_score:
                    best, best_score = (x, y), score
        if best is None:
            raise InputError(f"{self.plan.name}: no free start pose near the centre of the walkable space")
        k = self.params.robot.start_choice
        if k > 0:  # alternative starts: open spots spread over the mall, farthest from the centre first
            x0, y0, x1, y1 = walk.bounds
            spots = [
                (x, y)
                for x in np.arange(x0, x1, 2.0)
                for y in np.arange(y0, y1, 2.0)
                if self.world.clearance(x, y) > 1.2
            ]
            spots.sort(key=lambda q: -math.dist(q, best))
            if not spots:
                raise InputError(f"{self.plan.name}: no alternative start pose with 1.2 m of clearance")
            best = spots[min(len(spots) - 1, (k - 1) * max(1, len(spots) // 8))]
        yaw = max(
            np.linspace(-math.pi, math.pi, 24, endpoint=False),
            key=lambda a: self.world.clearance(best[0] + 3 * math.cos(a), best[1] + 3 * math.sin(a)),
        )
        return Pose2D(float(best[0]), float(best[1]), float(yaw))

    def reset(self, seed: int = 0) -> Observation:
        self._rng = np.random.default_rng(seed)
        self._t = 0.0
        self._pose = self.start_pose()
        self._odom = self._pose
        self._omega = 0.0
        return self._observe()

    @property
    def time(self) -> float:
        return self._t

    def set_pose(self, pose: Pose2D) -> Observation:
        """Put the robot at ``pose`` (tools and tests); odometry is reset to it."""
        if self.world.clearance(pose.x, pose.y) < self.params.robot.radius_m:
            raise InputError(f"pose ({pose.x:.2f}, {pose.y:.2f}) is not free for the robot")
        self._pose = self._odom = pose
        return self._observe()

    def step(self, command: VelocityCommand | PathCommand, dt: float) -> Observation:
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        p = self.params
        n = max(1, int(math.ceil(dt / p.control_dt)))
        h = dt / n
        bumped = False
        for _ in range(n):
            v, w = self._control(command)
            v = float(np.clip(v, -p.robot.v_max, p.robot.v_max))
            w = float(np.clip(w, -p.robot.omega_max, p.robot.omega_max))
            yaw = self._pose.yaw + w * h
            x = self._pose.x + v * h * math.cos(yaw)
            y = self._pose.y + v * h * math.sin(yaw)
            self._t += h
            if self.world.free_for_robot(x, y, self._t):
                moved = math.hypot(x - self._pose.x, y - self._pose.y)
                self._pose = Pose2D(x, y, _wrap(yaw))
            else:  # blocked by a wall or a person: turn in place, do not pass through
                bumped = True
                moved = 0.0
                self._pose = Pose2D(self._pose.x, self._pose.y, _wrap(yaw))
            self._omega = w
            self._advance_odometry(moved, w * h)
        return self._observe(bumped=bumped)

    def _control(self, command) -> tuple[float, float]:
        if isinstance(command, VelocityCommand):
            return command.v, command.omega
        if isinstance(command, PathCommand):
            return _pure_pursuit(self._pose, command.waypoints, self.params.robot.v_max, self.params.robot.omega_max)
        raise TypeError(f"unsupported command {type(command).__name__}")

    def _advance_odometry(self, moved: float, turned: float) -> None:
        drift = self.params.robot.odom_drift
        if drift == 0:
            self._odom = self._pose
            return
        # the estimate integrates noisy increments: error grows with distance travelled
        o = self._odom
        dd = moved * (1 + self._rng.normal(0, drift))
        dyaw = turned + self._rng.normal(0, drift * 0.5) * moved
        yaw = _wrap(o.yaw + dyaw)
        self._odom = Pose2D(o.x + dd * math.cos(yaw), o.y + dd * math.sin(yaw), yaw)

    def _observe(self, bumped: bool = False) -> Observation:
        p = self.params
        self.world.set_state(self._t, self._pose)
        rgb = depth = points = None
        if self._rng.random() >= p.camera.dropout_rate:
            rgb, depth, _ = self.world.render()
            rgb, depth = self._camera_effects(rgb, depth)
        if self._rng.random() >= p.lidar.dropout_rate:
            points = self.world.lidar_scan(self._pose)
            if p.lidar.range_noise_m > 0 and len(points):
                r = np.linalg.norm(points, axis=1, keepdims=True)
                points = points * (1 + self._rng.normal(0, p.lidar.range_noise_m, r.shape) / np.maximum(r, 1e-6))
                points = points.astype(np.float32)
        # sensor poses follow the robot's own (odometry) estimate of where it is
        offset = self._odom.matrix() @ np.linalg.inv(self._pose.matrix())
        cam = offset @ self.world.camera_pose()
        lidar = self._odom.matrix(z=p.lidar.height_m)
        return Observation(
            self._t, self._odom, rgb, depth, self.world.intrinsics, cam, points, lidar, meta={"bumped": bumped}
        )

    def _camera_effects(self, rgb: np.ndarray, depth: np.ndarray):
        c = self.params.camera
        depth = depth.copy()
        if c.depth_noise:
            finite = np.isfinite(depth)
            depth[finite] += self._rng.normal(0, 1, int(finite.sum())).astype(np.float32) * 0.005 * depth[finite] ** 2
        depth[(depth < c.depth_min_m) | (depth > c.depth_max_m) | ~np.isfinite(depth)] = np.nan
        if c.exposure != 1.0:
            rgb = np.clip(rgb.astype(np.float32) * c.exposure, 0, 255).astype(np.uint8)
        if c.motion_blur and abs(self._omega) > 0.05:
            import cv2

            k = int(min(31, max(3, abs(self._omega) * (1 / 30) * self.world.intrinsics.fx)))
            kernel = np.zeros((1, k), np.float32)
            kernel[0, :] = 1.0 / k
            rgb = cv2.filter2D(rgb, -1, kernel)
        return rgb, depth

    def venue_map(self) -> VenueMap:
        return self._venue_map

    @cached_property
    def _venue_map(self) -> VenueMap:
        vm = self.params.venue_map
        if vm.source == "paper":
            if self.params.world.source not in PAPER_SCALES:
                raise InputError(
                    "environment.params.venue_map.source: 'paper' needs world.source scene1 or scene2; "
                    "use 'generated' for other worlds"
                )
            return self._shown_subset(self._paper_venue)
        return self._generate_venue_map(None)

    def landmark_shop_ids(self) -> frozenset[str] | None:
        """Ids of the shops the venue map shows when ``venue_map.landmark_count`` is set (None: every shop)."""
        k = self.params.venue_map.landmark_count
        if k is None:
            return None
        from shapely.geometry import Polygon

        from .venue_gen import spread_selection

        shops = self.truth().shops
        if self.params.venue_map.source == "paper":  # the paper's map can show only its own landmarks
            names = set(self._paper_venue.names)
            shops = tuple(s for s in shops if s.name in names)
        if k > len(shops):
            raise InputError(
                f"environment.params.venue_map.landmark_count: {k} is more than the {len(shops)} shops of "
                f"{self.truth().name} the venue map can show"
            )
        centres = np.array([Polygon(s.polygon).representative_point().coords[0] for s in shops])
        rng = np.random.default_rng([self.params.world.seed, 0x1A4D])
        return frozenset(shops[i].id for i in spread_selection(centres, k, rng))

    def _shown_subset(self, venue: VenueMap) -> VenueMap:
        shown = self.landmark_shop_ids()
        if shown is None:
            return venue
        names = {s.name for s in self.truth().shops if s.id in shown}
        kept = tuple(lm for lm in venue.landmarks if lm.name in names)
        return dataclasses.replace(venue, landmarks=kept, meta={**venue.meta, "landmark_count": len(kept)})

    def write_venue_map(self, png: Path) -> VenueMap:
        """Draw the generated venue map to ``png`` (the same map :meth:`venue_map` returns)."""
        return self._generate_venue_map(png)

    def _generate_venue_map(self, png: Path | None) -> VenueMap:
        from .venue_gen import MapDistortion, generate_venue_map

        vm = self.params.venue_map
        d = MapDistortion(
            rotation_deg=vm.rotation_deg,
            warp=vm.warp,
            jitter_px=vm.jitter_px,
            drop_rate=vm.drop_rate,
            extra_labels=vm.extra_labels,
            shown=self.landmark_shop_ids(),
        )
        return generate_venue_map(self.truth(), np.random.default_rng(self.params.world.seed + 1), d, png)

    def robot_spec(self) -> RobotSpec:
        r = self.params.robot
        self.world.set_state(self._t, self._pose)
        base_T_camera = np.linalg.inv(self._pose.matrix()) @ self.world.camera_pose()
        base_T_lidar = np.eye(4)
        base_T_lidar[2, 3] = self.params.lidar.height_m
        return RobotSpec(r.radius_m, r.v_max, r.omega_max, self.world.intrinsics, base_T_camera, base_T_lidar)

    def ground_truth(self) -> SimMall:
        return self  # truth() and true_pose() below: a TruthProvider

    def truth(self) -> WorldTruth:
        return self.world.truth

    def true_pose(self) -> Pose2D:
        return self._pose

    def visible_signs(self, min_pixels: int = 1) -> dict[str, int]:
        self.world.set_state(self._t, self._pose)
        _, _, seg = self.world.render(segmentation=True)
        return {k: v for k, v in self.world.sign_pixels(seg).items() if v >= min_pixels}

    def close(self) -> None:
        if "world" in self.__dict__:
            self.world.close()


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _pure_pursuit(pose: Pose2D, waypoints, v_max: float, omega_max: float, lookahead: float = 0.8):
    """Velocity towards the path point ``lookahead`` ahead of the closest one; turn in place when facing away."""
    if not waypoints:
        return 0.0, 0.0
    pts = np.asarray(waypoints, dtype=float)
    here = np.array([pose.x, pose.y])
    # the closest point on the path, then walk ``lookahead`` further along it
    best_k, best_d, best_q = 0, math.inf, pts[0]
    for k in range(max(1, len(pts) - 1)):
        a, b = pts[k], pts[min(k + 1, len(pts) - 1)]
        ab = b - a
        u = float(np.clip((here - a) @ ab / (ab @ ab), 0, 1)) if ab @ ab > 0 else 0.0
        q = a + u * ab
        d = float(np.linalg.norm(here - q))
        if d < best_d:
            best_k, best_d, best_q = k, d, q
    target, left, prev = pts[-1], lookahead, best_q
    for k in range(best_k + 1, len(pts)):
        seg = float(np.linalg.norm(pts[k] - prev))
        if seg >= left:
            target = prev + (pts[k] - prev) * (left / seg)
            break
        left -= seg
        prev = pts[k]
    if float(np.linalg.norm(pts[-1] - here)) < 0.1:
        return 0.0, 0.0
    err = _wrap(math.atan2(target[1] - pose.y, target[0] - pose.x) - pose.yaw)
    omega = float(np.clip(2.0 * err, -omega_max, omega_max))
    v = 0.0 if abs(err) > math.radians(60) else v_max * math.cos(err)
    return v, omega


@hookimpl
def sigframe_register_components(registry) -> None:
    registry.add(SimMall)
