"""The MuJoCo world of a simulated mall: geometry, signs, pedestrians, robot, sensors.

MuJoCo renders (RGB + depth in one pass, segmentation for ground truth) and
casts the LiDAR rays (``mj_multiRay``); the robot and pedestrians are mocap
bodies moved kinematically, with the robot's collisions checked against a
clearance grid of the walkable space.
"""

from __future__ import annotations

import logging
import math
import os
import weakref
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sigframe.errors import InputError
from sigframe.truth import ShopTruth, SignTruth, WorldTruth
from sigframe.types import CameraIntrinsics, Pose2D

from .floorplan import FloorPlan
from .names import DISTRACTOR_TEXTS
from .signs import load_sign_image, render_sign, sample_style

log = logging.getLogger(__name__)

WALL_HEIGHT = 4.5
WALL_THICKNESS = 0.2
SIGN_OFFSET = 0.22  # sign panels stand this far off the wall's centre line (its face is at 0.1)
ROBOT_GROUP = 3  # geom group hidden from the robot's own camera
ROBOT_BASE_HEIGHT = 0.5


def _mujoco():
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    import mujoco

    return mujoco


@dataclass(frozen=True)
class SensorSpec:
    width: int = 640
    height: int = 480
    hfov_deg: float = 70.5
    camera_height: float = 1.1
    camera_pitch_deg: float = 12.0  # tilted up: shop signs hang 2-4 m high
    lidar_height: float = 0.9
    lidar_channels: int = 16
    lidar_azimuth_steps: int = 512
    lidar_vfov_deg: float = 90.0
    lidar_max_range: float = 50.0


@dataclass(frozen=True)
class Pedestrian:
    start: tuple[float, float]
    end: tuple[float, float]
    speed: float
    phase: float  # metres along the back-and-forth loop at t = 0

    def position(self, t: float) -> tuple[float, float, float]:
        """(x, y, heading) at time t, walking start -> end -> start at ``speed``."""
        (ax, ay), (bx, by) = self.start, self.end
        length = math.hypot(bx - ax, by - ay)
        s = (self.phase + self.speed * t) % (2 * length)
        forward = s <= length
        f = s / length if forward else 2 - s / length
        heading = math.atan2(by - ay, bx - ax) + (0.0 if forward else math.pi)
        return ax + f * (bx - ax), ay + f * (by - ay), heading


def _yaw_quat(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def _panel_quat(normal: tuple[float, float], roll: float = 0.0) -> list[float]:
    """Orientation of a box whose -y face (where MuJoCo maps the texture upright) faces ``normal``."""
    mujoco = _mujoco()
    nx_, ny_ = normal
    x = np.array([-ny_, nx_, 0.0])
    y = np.array([-nx_, -ny_, 0.0])
    z = np.array([0.0, 0.0, 1.0])
    if roll:
        c, s = math.cos(roll), math.sin(roll)
        x, z = c * x + s * z, -s * x + c * z
    mat = np.stack([x, y, z], axis=1).ravel()
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, mat)
    return quat.tolist()


class MallWorld:
    """A compiled MuJoCo mall with its ground truth and sensors."""

    def __init__(
        self,
        plan: FloorPlan,
        seed: int,
        sensors: SensorSpec = SensorSpec(),
        n_pedestrians: int = 8,
        sign_images: dict[str, Path] | None = None,
        distractor_rate: float = 0.6,
        robot_radius: float = 0.3,
    ) -> None:
        mujoco = _mujoco()
        self.plan = plan
        self.sensors = sensors
        self.robot_radius = robot_radius
        rng = np.random.default_rng(seed)
        spec = mujoco.MjSpec()
        spec.modelname = "sigframe_mall"
        spec.visual.global_.offwidth = sensors.width
        spec.visual.global_.offheight = sensors.height
        spec.visual.quality.shadowsize = 0  # shadows cost 3x on software GL
        spec.visual.headlight.ambient = [0.45, 0.45, 0.45]
        spec.visual.headlight.diffuse = [0.25, 0.25, 0.25]
        spec.visual.map.znear = 0.01
        spec.visual.map.zfar = 60.0
        spec.stat.extent = 1.0
        x0, y0, x1, y1 = plan.bounds
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        world = spec.worldbody
        # ceiling lights: a grid of point lights under the ceiling (no shadows: software GL)
        step = max(15.0, max(x1 - x0, y1 - y0) / 6)
        for lx in np.arange(x0 + step / 2, x1, step):
            for ly in np.arange(y0 + step / 2, y1, step):
                world.add_light(
                    pos=[float(lx), float(ly), WALL_HEIGHT - 0.3],
                    dir=[0, 0, -1],
                    diffuse=[0.25, 0.25, 0.24],
                    castshadow=False,
                    type=mujoco.mjtLightType.mjLIGHT_POINT,
                    attenuation=[1, 0.0, 0.0],
                )
        floor_tex = spec.add_texture(
            name="floor",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            rgb1=[0.72, 0.70, 0.66],
            rgb2=[0.64, 0.62, 0.58],
            width=64,
            height=64,
        )
        spec.add_material(name="floor", texrepeat=[1, 1], texuniform=True).textures[
            mujoco.mjtTextureRole.mjTEXROLE_RGB
        ] = floor_tex.name
        world.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            pos=[cx, cy, 0],
            size=[(x1 - x0) / 2 + 20, (y1 - y0) / 2 + 20, 0.1],
            material="floor",
        )
        world.add_geom(
            name="ceiling",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            rgba=[0.93, 0.93, 0.95, 1],
            pos=[cx, cy, WALL_HEIGHT + 0.05],
            size=[(x1 - x0) / 2 + 2, (y1 - y0) / 2 + 2, 0.05],
        )
        self._add_walls(spec, plan, rng)
        self.signs: list[SignTruth] = []
        self._sign_geoms: dict[str, list[str]] = {}
        shops = []
        for shop in plan.shops:
            sign_ids = self._add_shopfront(spec, shop, rng, (sign_images or {}).get(shop.name), distractor_rate)
            (ax, ay), (bx, by) = shop.front.coords[0], shop.front.coords[-1]
            shops.append(
                ShopTruth(
                    shop.id,
                    shop.name,
                    tuple(map(tuple, shop.polygon.exterior.coords)),
                    ((ax, ay), (bx, by)),
                    tuple(sign_ids),
                )
            )
        self._add_corridor_signs(spec, plan, rng)
        self.pedestrians = self._add_pedestrians(spec, plan, rng, n_pedestrians)
        robot = world.add_body(name="robot", mocap=True, pos=[0, 0, 0])
        robot.add_geom(
            name="robot_base",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[robot_radius, ROBOT_BASE_HEIGHT / 2, 0],
            pos=[0, 0, ROBOT_BASE_HEIGHT / 2],
            rgba=[0.2, 0.2, 0.2, 1],
            group=ROBOT_GROUP,
        )
        fovy = math.degrees(
            2 * math.atan(math.tan(math.radians(sensors.hfov_deg) / 2) * sensors.height / sensors.width)
        )
        # MuJoCo cameras look along -z with y up; the robot's x is forward, pitched up
        pitch = math.radians(sensors.camera_pitch_deg)
        robot.add_camera(
            name="rgbd",
            pos=[0.2, 0, sensors.camera_height],
            fovy=fovy,
            xyaxes=[0, -1, 0, -math.sin(pitch), 0, math.cos(pitch)],
        )
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        self.robot_body = self.model.body("robot").id
        self.robot_mocap = self.model.body_mocapid[self.robot_body]
        self.ped_mocap = [self.model.body_mocapid[self.model.body(f"ped{k}").id] for k in range(len(self.pedestrians))]
        self.camera_id = self.model.camera("rgbd").id
        mujoco.mj_kinematics(self.model, self.data)
        robot_top = max(ROBOT_BASE_HEIGHT, sensors.camera_height, sensors.lidar_height) + 0.1  # and its mounts
        self._clearance = _ClearanceGrid(plan, self.model, self.data, resolution=0.05, robot_top=robot_top)
        self.intrinsics = CameraIntrinsics.from_hfov(sensors.width, sensors.height, sensors.hfov_deg)
        self._geom_to_sign = {}
        for sid, names in self._sign_geoms.items():
            for name in names:
                self._geom_to_sign[self.model.geom(name).id] = sid
        self.truth = WorldTruth(
            name=plan.name,
            walkable=(tuple(map(tuple, plan.walkable.exterior.coords)),),
            holes=tuple(tuple(map(tuple, r.coords)) for r in plan.walkable.interiors),
            walls=tuple(plan.wall_segments()),
            shops=tuple(shops),
            signs=tuple(self.signs),
            attribution=plan.attribution,
        )
        self._renderer: _Renderer | None = None
        self._lidar_dirs = _lidar_directions(sensors)

    # ------------------------------------------------------------ building

    def _add_walls(self, spec, plan: FloorPlan, rng) -> None:
        mujoco = _mujoco()
        spec.add_material(name="wall", rgba=[0.86, 0.84, 0.80, 1])
        for k, (a, b) in enumerate(plan.wall_segments()):
            (ax, ay), (bx, by) = a, b
            length = math.hypot(bx - ax, by - ay)
            yaw = math.atan2(by - ay, bx - ax)
            spec.worldbody.add_geom(
                name=f"wall{k}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                material="wall",
                size=[length / 2 + WALL_THICKNESS / 2, WALL_THICKNESS / 2, WALL_HEIGHT / 2],
                pos=[(ax + bx) / 2, (ay + by) / 2, WALL_HEIGHT / 2],
                quat=_yaw_quat(yaw),
            )

    def _add_panel(
        self,
        spec,
        name: str,
        image: np.ndarray,
        centre,
        normal,
        width: float,
        height: float,
        glow: float = 0.0,
        roll: float = 0.0,
        double_sided: bool = False,
    ) -> list[str]:
        mujoco = _mujoco()
        h, w = image.shape[:2]
        tex = spec.add_texture(name=f"tex_{name}", type=mujoco.mjtTexture.mjTEXTURE_2D, width=w, height=h, nchannel=3)
        tex.data = np.ascontiguousarray(image[..., :3]).tobytes()
        mat = spec.add_material(
            name=f"mat_{name}",
            texuniform=False,
            texrepeat=[1, 1],
            emission=glow,
            specular=0.5 if glow == 0 else 0.2,
            shininess=0.6,
        )
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name
        names = []
        sides = [normal, (-normal[0], -normal[1])] if double_sided else [normal]
        for k, n in enumerate(sides):
            gname = f"{name}_{k}"
            offset = 0.025 * k  # back to back, never overlapping (z-fighting); each toward its own reader, so
            # the face a reader sees is that panel's upright -y face, not the other's mirrored back
            spec.worldbody.add_geom(
                name=gname,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                material=mat.name,
                size=[width / 2, 0.01, height / 2],
                pos=[centre[0] + n[0] * offset, centre[1] + n[1] * offset, centre[2]],
                quat=_panel_quat(n, roll),
            )
            names.append(gname)
        return names

    def _add_shopfront(self, spec, shop, rng, sign_image: Path | None, distractor_rate: float) -> list[str]:
        mujoco = _mujoco()
        (ax, ay), (bx, by) = shop.front.coords[0], shop.front.coords[-1]
        length = shop.front.length
        direction = np.array([bx - ax, by - ay]) / length
        normal = np.array(shop.inward)
        mid = (np.array([ax, ay]) + np.array([bx, by])) / 2
        # the shopfront: a coloured facade with a dark glazed lower part
        colour = [float(c) for c in rng.uniform(0.25, 0.9, 3)] + [1.0]
        for part, (z0, z1, rgba) in enumerate([(0.0, 2.3, [0.18, 0.22, 0.28, 1.0]), (2.3, 4.2, colour)]):
            c = mid + normal * (WALL_THICKNESS / 2 + 0.03)
            spec.worldbody.add_geom(
                name=f"front_{shop.id}_{part}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                rgba=rgba,
                size=[length / 2, 0.02, (z1 - z0) / 2],
                pos=[c[0], c[1], (z0 + z1) / 2],
                quat=_panel_quat(tuple(normal)),
            )
        ids = []
        if sign_image is not None:
            if not sign_image.exists():
                raise InputError(f"{sign_image}: sign image for shop {shop.name!r} does not exist")
            image, style_desc, glow = load_sign_image(sign_image), f"user:{sign_image.name}", 0.0
        else:
            style = sample_style(rng, shop.name)
            image, style_desc, glow = render_sign(shop.name, style, rng), style.describe(), style.glow
        # Real letter heights: 0.25-0.6 m for mall shop signs; a 96 px font line has
        # about 72 px tall capitals, which sets the texture's metres per pixel.
        scale = float(rng.uniform(0.25, 0.6)) / 72.0
        height, width = image.shape[0] * scale, image.shape[1] * scale
        if sign_image is not None:  # a photo has no known letter size: make it 1 m tall
            height, width = 1.0, image.shape[1] / image.shape[0]
        if width > 0.9 * length or height > 1.6:
            shrink = min(0.9 * length / width, 1.6 / height)
            width, height = width * shrink, height * shrink
        z = float(np.clip(rng.uniform(2.6, 3.4), 2.0 + height / 2, 4.0 - height / 2 + 0.4))
        centre = mid + normal * SIGN_OFFSET
        roll = float(rng.normal(0, math.radians(3))) if rng.random() < 0.25 else 0.0  # askew mounts
        sid = f"sign_{shop.id}"
        self._sign_geoms[sid] = self._add_panel(
            spec, sid, image, (centre[0], centre[1], z), tuple(normal), width, height, glow, roll
        )
        self.signs.append(
            SignTruth(
                sid,
                shop.name,
                shop.id,
                True,
                (float(centre[0]), float(centre[1]), z),
                (float(normal[0]), float(normal[1])),
                width,
                height,
                style_desc,
            )
        )
        ids.append(sid)
        if sign_image is None and rng.random() < 0.3 and length > 3.0:
            # a blade sign: perpendicular to the front, read from along the corridor
            style = sample_style(rng, shop.name)
            blade = render_sign(shop.name, style, rng)
            bh = 0.45
            bw = min(1.4, bh * blade.shape[1] / blade.shape[0])
            bh = bw * blade.shape[0] / blade.shape[1]
            end = np.array([bx, by]) - direction * 0.4 + normal * (bw / 2 + 0.15)
            bid = f"blade_{shop.id}"
            self._sign_geoms[bid] = self._add_panel(
                spec, bid, blade, (end[0], end[1], 3.0), tuple(direction), bw, bh, style.glow, double_sided=True
            )
            self.signs.append(
                SignTruth(
                    bid,
                    shop.name,
                    shop.id,
                    True,
                    (float(end[0]), float(end[1]), 3.0),
                    (float(direction[0]), float(direction[1])),
                    bw,
                    bh,
                    style.describe() + "/blade",
                )
            )
            ids.append(bid)
        if rng.random() < distractor_rate and length > 2.5:
            text = str(rng.choice(DISTRACTOR_TEXTS))
            style = sample_style(rng, text, distractor=True)
            img = render_sign(text, style, rng, px_per_line=64)
            dh = float(rng.uniform(0.25, 0.5))
            dw = min(dh * img.shape[1] / img.shape[0], 0.45 * length)
            dh = dw * img.shape[0] / img.shape[1]
            pos = np.array([ax, ay]) + direction * (dw / 2 + 0.3) + normal * SIGN_OFFSET
            did = f"promo_{shop.id}"
            zd = float(rng.uniform(1.3, 2.0))
            self._sign_geoms[did] = self._add_panel(
                spec, did, img, (pos[0], pos[1], zd), tuple(normal), dw, dh, style.glow
            )
            self.signs.append(
                SignTruth(
                    did,
                    text,
                    shop.id,
                    False,
                    (float(pos[0]), float(pos[1]), zd),
                    (float(normal[0]), float(normal[1])),
                    dw,
                    dh,
                    style.describe(),
                )
            )
        return ids

    def _add_corridor_signs(self, spec, plan: FloorPlan, rng) -> None:
        """Hanging EXIT / directory signs over the corridors: text that is never a landmark."""
        from shapely.geometry import Point

        inner = plan.walkable.buffer(-2.0)
        if inner.is_empty:
            return
        count = max(1, int(plan.walkable.area / 400))
        x0, y0, x1, y1 = inner.bounds
        placed = 0
        for _ in range(50 * count):
            if placed >= count:
                break
            p = (rng.uniform(x0, x1), rng.uniform(y0, y1))
            if not inner.contains(Point(p)):
                continue
            text = str(rng.choice(["EXIT 出口", "DIRECTORY", "LIFT 升降機", "TOILETS 洗手間", "CARPARK"]))
            style = sample_style(rng, text, distractor=True)
            img = render_sign(text, style, rng, px_per_line=64)
            h = 0.3
            w = h * img.shape[1] / img.shape[0]
            yaw = rng.uniform(0, math.pi)
            n = (math.cos(yaw), math.sin(yaw))
            sid = f"hang{placed}"
            self._sign_geoms[sid] = self._add_panel(
                spec, sid, img, (p[0], p[1], 3.2), n, w, h, style.glow, double_sided=True
            )
            self.signs.append(
                SignTruth(sid, text, None, False, (p[0], p[1], 3.2), n, w, h, style.describe() + "/hanging")
            )
            placed += 1

    def _add_pedestrians(self, spec, plan: FloorPlan, rng, count: int) -> list[Pedestrian]:
        from shapely.geometry import LineString, Point

        mujoco = _mujoco()
        free = plan.walkable.buffer(-0.6)
        peds: list[Pedestrian] = []
        if free.is_empty or count <= 0:
            return peds
        x0, y0, x1, y1 = free.bounds
        for _ in range(200 * count):
            if len(peds) >= count:
                break
            a = (rng.uniform(x0, x1), rng.uniform(y0, y1))
            if not free.contains(Point(a)):
                continue
            heading = rng.uniform(0, 2 * math.pi)
            for length in (25.0, 15.0, 10.0, 6.0):  # the longest straight walk that stays free
                b = (a[0] + length * math.cos(heading), a[1] + length * math.sin(heading))
                if free.contains(LineString([a, b])):
                    peds.append(Pedestrian(a, b, float(rng.uniform(0.9, 1.4)), float(rng.uniform(0, 2 * length))))
                    break
        for k, ped in enumerate(peds):
            body = spec.worldbody.add_body(name=f"ped{k}", mocap=True, pos=[ped.start[0], ped.start[1], 0])
            shirt = [float(c) for c in rng.uniform(0.1, 0.9, 3)] + [1.0]
            body.add_geom(
                name=f"ped{k}_body",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                size=[0.22, 0.45, 0],
                pos=[0, 0, 0.9],
                rgba=shirt,
            )
            body.add_geom(
                name=f"ped{k}_head",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[0.11, 0, 0],
                pos=[0, 0, 1.62],
                rgba=[0.85, 0.7, 0.55, 1],
            )
        return peds

    # ------------------------------------------------------------ state

    def set_state(self, t: float, pose: Pose2D) -> None:
        mujoco = _mujoco()
        self.data.mocap_pos[self.robot_mocap] = [pose.x, pose.y, 0.0]
        self.data.mocap_quat[self.robot_mocap] = _yaw_quat(pose.yaw)
        for k, ped in enumerate(self.pedestrians):
            x, y, heading = ped.position(t)
            self.data.mocap_pos[self.ped_mocap[k]] = [x, y, 0.0]
            self.data.mocap_quat[self.ped_mocap[k]] = _yaw_quat(heading)
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def pedestrian_positions(self, t: float) -> np.ndarray:
        return np.array([p.position(t)[:2] for p in self.pedestrians]).reshape(-1, 2)

    def clearance(self, x: float, y: float) -> float:
        """Distance (m) from (x, y) to the nearest thing the robot's body can touch (a wall's or a shopfront's
        face); negative in one or outside the walkable space."""
        return self._clearance.at(x, y)

    def free_for_robot(self, x: float, y: float, t: float) -> bool:
        if self.clearance(x, y) < self.robot_radius:
            return False
        peds = self.pedestrian_positions(t)
        return not len(peds) or float(np.min(np.hypot(peds[:, 0] - x, peds[:, 1] - y))) > self.robot_radius + 0.25

    # ------------------------------------------------------------ sensors

    def camera_pose(self) -> np.ndarray:
        """world_T_camera in the OpenCV convention (x right, y down, z forward)."""
        pos = self.data.cam_xpos[self.camera_id]
        rot = self.data.cam_xmat[self.camera_id].reshape(3, 3)  # MuJoCo: x right, y up, -z forward
        T = np.eye(4)
        T[:3, :3] = rot @ np.diag([1.0, -1.0, -1.0])
        T[:3, 3] = pos
        return T

    def render(self, segmentation: bool = False):
        if self._renderer is None:
            self._renderer = _Renderer(self.model, self.sensors.width, self.sensors.height)
        return self._renderer.render(self.data, self.camera_id, segmentation)

    def sign_pixels(self, seg: np.ndarray) -> dict[str, int]:
        ids, counts = np.unique(seg[seg >= 0], return_counts=True)
        out: dict[str, int] = {}
        for gid, cnt in zip(ids, counts):
            sid = self._geom_to_sign.get(int(gid))
            if sid is not None:
                out[sid] = out.get(sid, 0) + int(cnt)
        return out

    def lidar_scan(self, pose: Pose2D) -> np.ndarray:
        """(N, 3) LiDAR hits in the LiDAR frame (x forward, z up), before noise."""
        mujoco = _mujoco()
        c, s = math.cos(pose.yaw), math.sin(pose.yaw)
        rot = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
        dirs_world = self._lidar_dirs @ rot.T
        n = len(dirs_world)
        geomid = np.zeros(n, np.int32)
        dist = np.zeros(n, np.float64)
        origin = np.array([pose.x, pose.y, self.sensors.lidar_height])
        mujoco.mj_multiRay(
            self.model,
            self.data,
            origin,
            dirs_world.ravel(),
            None,
            1,
            self.robot_body,
            geomid,
            dist,
            None,
            n,
            self.sensors.lidar_max_range,
        )
        hit = dist >= 0
        return (self._lidar_dirs[hit] * dist[hit, None]).astype(np.float32)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _lidar_directions(s: SensorSpec) -> np.ndarray:
    elev = (
        np.radians(np.linspace(-s.lidar_vfov_deg / 2, s.lidar_vfov_deg / 2, s.lidar_channels))
        if s.lidar_channels > 1
        else np.zeros(1)
    )
    az = np.linspace(-math.pi, math.pi, s.lidar_azimuth_steps, endpoint=False)
    E, A = np.meshgrid(elev, az, indexing="ij")
    return np.stack([np.cos(E) * np.cos(A), np.cos(E) * np.sin(A), np.sin(E)], axis=-1).reshape(-1, 3)


class _ClearanceGrid:
    """Distance to the nearest obstacle on a grid over the walkable space (for collision checks).

    The obstacles are the world's static geoms as built (walls with their ends, shopfronts), every one that
    reaches below the robot's top, not the walkable outline: the LiDAR sees those, and a robot kept from
    the outline alone sank its body into a wall, nearer to it than the LiDAR's minimum range."""

    def __init__(self, plan: FloorPlan, model, data, resolution: float, robot_top: float) -> None:
        import cv2

        mujoco = _mujoco()
        x0, y0, x1, y1 = plan.bounds
        self.origin = (x0 - 1.0, y0 - 1.0)
        self.res = resolution
        w = int(math.ceil((x1 - x0 + 2) / resolution))
        h = int(math.ceil((y1 - y0 + 2) / resolution))

        def px(points) -> np.ndarray:
            return np.round((np.asarray(points)[:, :2] - self.origin) / resolution).astype(np.int32)

        free = np.zeros((h, w), np.uint8)
        cv2.fillPoly(free, [px(plan.walkable.exterior.coords)], 1)
        for ring in plan.walkable.interiors:
            cv2.fillPoly(free, [px(ring.coords)], 0)
        unit = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
        for g in range(model.ngeom):
            if model.geom_bodyid[g] != 0 or model.geom_type[g] == mujoco.mjtGeom.mjGEOM_PLANE:
                continue  # moving bodies (robot, people) are checked apart; the floor is under everyone
            centre, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
            corners = data.geom_xpos[g] + (centre + unit * half) @ data.geom_xmat[g].reshape(3, 3).T
            if corners[:, 2].min() >= robot_top or corners[:, 2].max() <= 0.0:
                continue  # signs overhead, the ceiling
            hull = cv2.convexHull(px(corners))
            cv2.fillConvexPoly(free, hull, 0)
            cv2.polylines(free, [hull], True, 0)  # a facade thinner than a cell still blocks its cells
        self.dist = cv2.distanceTransform(free, cv2.DIST_L2, 5) * resolution

    def at(self, x: float, y: float) -> float:
        i = int(round((y - self.origin[1]) / self.res))
        j = int(round((x - self.origin[0]) / self.res))
        if 0 <= i < self.dist.shape[0] and 0 <= j < self.dist.shape[1]:
            d = float(self.dist[i, j])
            return d if d > 0 else -1.0
        return -1.0


class _Renderer:
    """One offscreen GL context; RGB and depth read from a single render pass."""

    def __init__(self, model, width: int, height: int) -> None:
        mujoco = _mujoco()
        self.model = model
        self.width, self.height = width, height
        self.gl = mujoco.GLContext(width, height)
        self.gl.make_current()
        self.scene = mujoco.MjvScene(model, maxgeom=max(1000, model.ngeom + 100))
        self.option = mujoco.MjvOption()
        self.option.geomgroup[ROBOT_GROUP] = 0
        self.camera = mujoco.MjvCamera()
        self.camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.viewport = mujoco.MjrRect(0, 0, width, height)
        self.rgb = np.zeros((height, width, 3), np.uint8)
        self.depth = np.zeros((height, width), np.float32)
        extent = model.stat.extent
        self.near = model.vis.map.znear * extent
        self.far = model.vis.map.zfar * extent
        # free the GL context before interpreter shutdown tears down its bindings
        self._finalizer = weakref.finalize(self, _free_gl, self.context, self.gl)

    def render(self, data, camera_id: int, segmentation: bool):
        mujoco = _mujoco()
        self.gl.make_current()
        self.camera.fixedcamid = camera_id
        mujoco.mjv_updateScene(self.model, data, self.option, None, self.camera, mujoco.mjtCatBit.mjCAT_ALL, self.scene)
        mujoco.mjr_render(self.viewport, self.scene, self.context)
        mujoco.mjr_readPixels(self.rgb, self.depth, self.viewport, self.context)
        rgb = np.flipud(self.rgb).copy()
        d = np.flipud(self.depth)
        depth = (self.near / (1.0 - d * (1.0 - self.near / self.far))).astype(np.float32)
        depth[d >= 1.0] = np.inf
        seg = None
        if segmentation:
            self.scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 1
            self.scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 1
            mujoco.mjr_render(self.viewport, self.scene, self.context)
            seg_rgb = np.zeros((self.height, self.width, 3), np.uint8)
            mujoco.mjr_readPixels(seg_rgb, None, self.viewport, self.context)
            self.scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 0
            self.scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 0
            ids = (
                seg_rgb[..., 0].astype(np.int32)
                + (seg_rgb[..., 1].astype(np.int32) << 8)
                + (seg_rgb[..., 2].astype(np.int32) << 16)
            ) - 1
            ids = np.flipud(ids)
            # segid -> geom id (only geoms are drawn in the scene's geom list here)
            seg = np.full(ids.shape, -1, np.int32)
            valid = (ids >= 0) & (ids < self.scene.ngeom)
            objid = np.array([self.scene.geoms[i].objid for i in range(self.scene.ngeom)], np.int32)
            objtype = np.array([self.scene.geoms[i].objtype for i in range(self.scene.ngeom)], np.int32)
            geom_ids = np.where(objtype == int(mujoco.mjtObj.mjOBJ_GEOM), objid, -1)
            seg[valid] = geom_ids[ids[valid]]
        return rgb, depth, seg

    def close(self) -> None:
        self._finalizer()


def _free_gl(context, gl) -> None:
    for resource in (context, gl):
        try:
            resource.free()
        except Exception:  # already freed
            pass
