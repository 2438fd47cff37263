"""Small typed objects that flow between the pipeline's stages.

Frames: the world frame is metric, z up, x/y on the floor. A camera frame
follows the OpenCV convention (x right, y down, z forward). Poses are 2D
(x, y, yaw) for the robot base; sensor poses are 4x4 homogeneous transforms
``world_T_sensor`` (a point p in sensor coordinates is ``T @ [p, 1]`` in world).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Pose2D:
    """Robot base pose on the floor: metres and radians (yaw from +x, counter-clockwise)."""

    x: float
    y: float
    yaw: float

    def __post_init__(self) -> None:  # plain floats, whatever numeric type came in
        for name in ("x", "y", "yaw"):
            object.__setattr__(self, name, float(getattr(self, name)))

    @property
    def xy(self) -> np.ndarray:
        return np.array([self.x, self.y])

    def matrix(self, z: float = 0.0) -> np.ndarray:
        """4x4 world_T_base with the base at height ``z``."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.array([[c, -s, 0, self.x], [s, c, 0, self.y], [0, 0, 1, z], [0, 0, 0, 1]], dtype=float)


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of an image of ``width`` x ``height`` pixels."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    @classmethod
    def from_hfov(cls, width: int, height: int, hfov_deg: float) -> CameraIntrinsics:
        fx = (width / 2.0) / math.tan(math.radians(hfov_deg) / 2.0)
        return cls(fx, fx, (width - 1) / 2.0, (height - 1) / 2.0, width, height)

    @property
    def vfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan((self.height / 2.0) / self.fy))

    @property
    def hfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan((self.width / 2.0) / self.fx))

    def matrix(self) -> np.ndarray:
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1]], dtype=float)


@dataclass(frozen=True)
class RobotSpec:
    """What the robot knows of itself: footprint, speed limits and sensor calibration.

    An environment provides it (the simulator from its robot params, a bag
    replay from its topics and params, a robot from its URDF) and every
    component gets it at build time; no component reads another's params.
    ``base_T_camera`` and ``base_T_lidar`` are 4x4 extrinsics (sensor frame in
    the base frame; the camera frame follows OpenCV).
    """

    radius_m: float
    v_max: float
    omega_max: float
    intrinsics: CameraIntrinsics
    base_T_camera: np.ndarray = field(compare=False)
    base_T_lidar: np.ndarray = field(compare=False)

    def __post_init__(self) -> None:
        for name in ("radius_m", "v_max", "omega_max"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"RobotSpec.{name} must be a positive number, got {value!r}")
            object.__setattr__(self, name, value)
        for name in ("base_T_camera", "base_T_lidar"):
            matrix = np.asarray(getattr(self, name), dtype=float)
            if matrix.shape != (4, 4) or not np.all(np.isfinite(matrix)):
                raise ValueError(f"RobotSpec.{name} must be a finite 4x4 transform, got shape {matrix.shape}")
            object.__setattr__(self, name, matrix)


@dataclass(frozen=True)
class Observation:
    """What the robot's sensors give at one time step; no ground truth in here.

    ``rgb`` (H, W, 3) uint8; ``depth`` (H, W) float32 metres along the optical
    axis, NaN where there is no return; ``lidar_points`` (N, 3) float32 in the
    LiDAR frame (x forward, z up); ``pose`` the robot's estimate of its base pose
    (odometry, may drift). ``rgb``/``depth``/``lidar_points`` are None on a dropout.
    """

    t: float
    pose: Pose2D
    rgb: np.ndarray | None
    depth: np.ndarray | None
    intrinsics: CameraIntrinsics
    world_T_camera: np.ndarray
    lidar_points: np.ndarray | None
    world_T_lidar: np.ndarray
    meta: dict = field(default_factory=dict, compare=False)


@dataclass(frozen=True)
class VelocityCommand:
    """Differential-drive command: linear (m/s) and angular (rad/s) velocity."""

    v: float
    omega: float


@dataclass(frozen=True)
class PathCommand:
    """Follow these (x, y) waypoints, in the world frame, with the platform's controller."""

    waypoints: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class TextRegion:
    """One text region a spotter found in an image (paper IV-B: r^2D and its feature e^2D).

    ``quad`` (4, 2) image pixels, clockwise from top-left; ``text``/``score``
    the spotter's own reading (used by OCR baselines only); ``feature`` the
    L2-normalised latent descriptor before the recognition head; ``char_probs``
    the time-averaged character posterior (a soft bag of characters).
    """

    quad: np.ndarray
    text: str
    score: float
    det_score: float
    feature: np.ndarray
    char_probs: np.ndarray | None = None
    crop: np.ndarray | None = None  # the rectified RGB crop (for image-level recognizers such as CLIP)

    @property
    def box(self) -> tuple[float, float, float, float]:
        return quad_box(self.quad)

    @property
    def area(self) -> float:
        x0, y0, x1, y1 = self.box
        return (x1 - x0) * (y1 - y0)


@dataclass(frozen=True)
class Frontier:
    """A frontier point f: free space bordering unknown, with its information gain (unknown m^2 nearby)."""

    xy: tuple[float, float]
    gain: float


@dataclass(frozen=True)
class Viewpoint:
    """A pose from which to read a sign candidate better (paper IV-C, exploitation)."""

    pose: Pose2D
    score: float  # s_v: the recognition score of the sign's text
    instance_id: int


@dataclass(frozen=True)
class Goal:
    """The next best pose c_{t+1} and why it was chosen."""

    xy: tuple[float, float]
    yaw: float | None
    kind: str  # "frontier" | "viewpoint"
    utility: float
    ref: int | None = None  # viewpoint's instance id


def quad_box(quad: np.ndarray) -> tuple[float, float, float, float]:
    """Axis-aligned (x0, y0, x1, y1) of an image quadrilateral."""
    x0, y0 = quad.min(axis=0)
    x1, y1 = quad.max(axis=0)
    return float(x0), float(y0), float(x1), float(y1)
