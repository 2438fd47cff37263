"""Observations <-> ROS 2 messages, with no ROS installation.

Messages are plain dicts of the ROS 2 message fields (what ``mcap_ros2``
encodes) on the way out, and attribute objects (what ``rosbags``
deserialises) on the way in; the readers accept both. Message definitions
come from rosbags' ROS 2 Humble type store. Conventions follow the drivers:
colour as ``sensor_msgs/msg/CompressedImage`` (JPEG) or ``Image`` (``rgb8``,
``bgr8``), aligned depth as ``Image`` ``16UC1`` millimetres (0 = no return,
as realsense2_camera publishes it) or ``32FC1`` metres, LiDAR as
``PointCloud2`` with float32 ``x``, ``y``, ``z``, poses as ``Odometry`` and
``TFMessage``.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import cv2
import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from ..errors import InputError
from ..types import CameraIntrinsics, Pose2D

IMAGE = "sensor_msgs/msg/Image"
COMPRESSED_IMAGE = "sensor_msgs/msg/CompressedImage"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
POINT_CLOUD2 = "sensor_msgs/msg/PointCloud2"
ODOMETRY = "nav_msgs/msg/Odometry"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
FLOAT32 = 7  # sensor_msgs/PointField datatype


class TopicMap(BaseModel):
    """Topic names; defaults follow the realsense2_camera (ROS 2) and ouster-ros drivers."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    color: str = Field(
        "/camera/camera/color/image_raw/compressed", description="colour image (Image or CompressedImage)"
    )
    depth: str = Field("/camera/camera/aligned_depth_to_color/image_raw", description="depth aligned to colour (Image)")
    camera_info: str = Field("/camera/camera/color/camera_info", description="colour camera intrinsics")
    points: str = Field("/ouster/points", description="LiDAR point cloud (PointCloud2, x/y/z float32)")
    odom: str = Field("/odom", description="base pose estimate (nav_msgs/Odometry)")
    tf: str = Field("/tf", description="dynamic transforms")
    tf_static: str = Field("/tf_static", description="sensor extrinsics")


class FrameNames(BaseModel):
    """Frame ids of the robot's transform tree."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    odom: str = "odom"
    base: str = "base_link"
    camera: str = "camera_color_optical_frame"
    lidar: str = "os_lidar"


@functools.cache
def message_definition(msgtype: str) -> str:
    """The ROS 2 message definition text of ``msgtype`` with its dependencies (the MCAP ``ros2msg`` schema)."""
    from rosbags.typesys import Stores, get_typestore

    text, _ = get_typestore(Stores.ROS2_HUMBLE).generate_msgdef(msgtype, ros_version=2)
    return text


# ---------------------------------------------------------------- out: observations to messages


def stamp(t: float) -> dict[str, int]:
    sec = math.floor(t)
    return {"sec": int(sec), "nanosec": int(round((t - sec) * 1e9)) % 1_000_000_000}


def header(t: float, frame_id: str) -> dict[str, Any]:
    return {"stamp": stamp(t), "frame_id": frame_id}


def compressed_image(t: float, frame_id: str, rgb: np.ndarray, quality: int = 90) -> dict[str, Any]:
    ok, jpeg = cv2.imencode(".jpg", np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:
        raise ValueError("JPEG encoding failed")
    return {"header": header(t, frame_id), "format": "rgb8; jpeg compressed bgr8", "data": jpeg.tobytes()}


def depth_image(t: float, frame_id: str, depth_m: np.ndarray) -> dict[str, Any]:
    """Depth in metres (NaN: no return) as 16UC1 millimetres, 0 where there is no return."""
    mm = np.where(np.isfinite(depth_m), np.clip(np.round(depth_m * 1000.0), 0, 65535), 0).astype("<u2")
    h, w = mm.shape
    return {
        "header": header(t, frame_id),
        "height": h,
        "width": w,
        "encoding": "16UC1",
        "is_bigendian": 0,
        "step": 2 * w,
        "data": mm.tobytes(),
    }


def camera_info(t: float, frame_id: str, k: CameraIntrinsics) -> dict[str, Any]:
    K = [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0]
    P = [k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return {
        "header": header(t, frame_id),
        "height": k.height,
        "width": k.width,
        "distortion_model": "plumb_bob",
        "d": [0.0] * 5,
        "k": K,
        "r": [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
        "p": P,
        "binning_x": 0,
        "binning_y": 0,
        "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
    }


def point_cloud(t: float, frame_id: str, points: np.ndarray) -> dict[str, Any]:
    pts = np.ascontiguousarray(points, dtype="<f4").reshape(-1, 3)
    fields = [{"name": n, "offset": 4 * i, "datatype": FLOAT32, "count": 1} for i, n in enumerate("xyz")]
    return {
        "header": header(t, frame_id),
        "height": 1,
        "width": len(pts),
        "fields": fields,
        "is_bigendian": False,
        "point_step": 12,
        "row_step": 12 * len(pts),
        "data": pts.tobytes(),
        "is_dense": True,
    }


def _quaternion_yaw(yaw: float) -> dict[str, float]:
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}


def odometry(t: float, frames: FrameNames, pose: Pose2D) -> dict[str, Any]:
    zero6 = [0.0] * 36
    return {
        "header": header(t, frames.odom),
        "child_frame_id": frames.base,
        "pose": {
            "pose": {"position": {"x": pose.x, "y": pose.y, "z": 0.0}, "orientation": _quaternion_yaw(pose.yaw)},
            "covariance": zero6,
        },
        "twist": {
            "twist": {"linear": {"x": 0.0, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.0}},
            "covariance": zero6,
        },
    }


def transform(t: float, parent: str, child: str, matrix: np.ndarray) -> dict[str, Any]:
    q = rotation_to_quaternion(np.asarray(matrix)[:3, :3])
    x, y, z = (float(v) for v in np.asarray(matrix)[:3, 3])
    return {
        "header": header(t, parent),
        "child_frame_id": child,
        "transform": {
            "translation": {"x": x, "y": y, "z": z},
            "rotation": {"x": q[0], "y": q[1], "z": q[2], "w": q[3]},
        },
    }


def tf_message(transforms: list[dict[str, Any]]) -> dict[str, Any]:
    return {"transforms": transforms}


def rotation_to_quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation matrix (OpenCV's Rodrigues, then the axis-angle)."""
    rvec, _ = cv2.Rodrigues(np.asarray(R, dtype=np.float64))
    angle = float(np.linalg.norm(rvec))
    if angle < 1e-12:
        return (0.0, 0.0, 0.0, 1.0)
    axis = rvec.ravel() / angle
    s = math.sin(angle / 2)
    return (float(axis[0] * s), float(axis[1] * s), float(axis[2] * s), math.cos(angle / 2))


# ---------------------------------------------------------------- in: messages to arrays


def _get(msg: Any, name: str) -> Any:
    """A field of a dict or attribute message; ROS 1 spells some in capitals (CameraInfo's K, D, R, P)."""
    if isinstance(msg, dict):
        return msg[name] if name in msg else msg[name.upper()]
    return getattr(msg, name) if hasattr(msg, name) else getattr(msg, name.upper())


def stamp_seconds(msg: Any) -> float:
    s = _get(_get(msg, "header"), "stamp")
    return float(_get(s, "sec")) + 1e-9 * float(_get(s, "nanosec"))


def read_color(msg: Any, msgtype: str, topic: str) -> np.ndarray:
    """An RGB uint8 image from a CompressedImage (JPEG/PNG) or an Image (rgb8, bgr8, rgba8, bgra8, mono8)."""
    if msgtype == COMPRESSED_IMAGE:
        img = cv2.imdecode(np.frombuffer(bytes(_get(msg, "data")), np.uint8), cv2.IMREAD_COLOR)
        if img is None:
            raise InputError(f"{topic}: a CompressedImage ({_get(msg, 'format')!r}) does not decode")
        return np.ascontiguousarray(img[..., ::-1])
    encoding = str(_get(msg, "encoding")).lower()
    h, w, step = int(_get(msg, "height")), int(_get(msg, "width")), int(_get(msg, "step"))
    channels = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "mono8": 1}.get(encoding)
    if channels is None:
        raise InputError(f"{topic}: colour encoding {encoding!r} is not supported (rgb8, bgr8, rgba8, bgra8, mono8)")
    rows = np.frombuffer(bytes(_get(msg, "data")), np.uint8).reshape(h, step)[:, : w * channels]
    img = rows.reshape(h, w, channels)
    if encoding == "mono8":
        return np.repeat(img, 3, axis=2)
    if encoding.startswith("bgr"):
        img = img[..., 2::-1]
    return np.ascontiguousarray(img[..., :3])


def read_depth(msg: Any, topic: str) -> np.ndarray:
    """Depth in metres (float32, NaN where there is no return) from a 16UC1 (mm) or 32FC1 (m) Image."""
    encoding = str(_get(msg, "encoding")).upper()
    h, w, step = int(_get(msg, "height")), int(_get(msg, "width")), int(_get(msg, "step"))
    big = bool(_get(msg, "is_bigendian"))
    if encoding in ("16UC1", "MONO16"):
        raw = np.frombuffer(bytes(_get(msg, "data")), ">u2" if big else "<u2").reshape(h, step // 2)[:, :w]
        depth = raw.astype(np.float32) / 1000.0
        depth[raw == 0] = np.nan
        return depth
    if encoding == "32FC1":
        depth = np.frombuffer(bytes(_get(msg, "data")), ">f4" if big else "<f4").reshape(h, step // 4)[:, :w]
        depth = depth.astype(np.float32)
        depth[~(depth > 0)] = np.nan
        return depth
    raise InputError(f"{topic}: depth encoding {encoding!r} is not supported (16UC1 millimetres or 32FC1 metres)")


def read_points(msg: Any, topic: str) -> np.ndarray:
    """(N, 3) float32 x, y, z of a PointCloud2 (any point layout with float32 x/y/z); non-finite points dropped."""
    fields = {str(_get(f, "name")): (int(_get(f, "offset")), int(_get(f, "datatype"))) for f in _get(msg, "fields")}
    missing = [n for n in "xyz" if n not in fields]
    if missing or any(fields[n][1] != FLOAT32 for n in "xyz"):
        raise InputError(f"{topic}: PointCloud2 needs float32 x, y, z fields, has {sorted(fields)}")
    step, n = int(_get(msg, "point_step")), int(_get(msg, "width")) * int(_get(msg, "height"))
    dtype = np.dtype(
        {
            "names": list("xyz"),
            "formats": [">f4" if _get(msg, "is_bigendian") else "<f4"] * 3,
            "offsets": [fields[c][0] for c in "xyz"],
            "itemsize": step,
        }
    )
    cloud = np.frombuffer(bytes(_get(msg, "data")), dtype, count=n)
    pts = np.stack([cloud["x"], cloud["y"], cloud["z"]], axis=1).astype(np.float32)
    return pts[np.isfinite(pts).all(axis=1)]


def read_intrinsics(msg: Any) -> CameraIntrinsics:
    k = [float(v) for v in _get(msg, "k")]
    return CameraIntrinsics(k[0], k[4], k[2], k[5], int(_get(msg, "width")), int(_get(msg, "height")))


def read_odometry(msg: Any) -> tuple[float, Pose2D]:
    pose = _get(_get(msg, "pose"), "pose")
    p, q = _get(pose, "position"), _get(pose, "orientation")
    return stamp_seconds(msg), Pose2D(float(_get(p, "x")), float(_get(p, "y")), quaternion_yaw(q))


def quaternion_yaw(q: Any) -> float:
    x, y, z, w = (float(_get(q, c)) for c in "xyzw")
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def read_transforms(msg: Any) -> list[tuple[float, str, str, np.ndarray]]:
    """(t, parent, child, parent_T_child 4x4) of every transform of a TFMessage."""
    out = []
    for tr in _get(msg, "transforms"):
        tt, r = _get(_get(tr, "transform"), "translation"), _get(_get(tr, "transform"), "rotation")
        x, y, z, w = (float(_get(r, c)) for c in "xyzw")
        R = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, (float(_get(tt, "x")), float(_get(tt, "y")), float(_get(tt, "z")))
        out.append((stamp_seconds(tr), str(_get(_get(tr, "header"), "frame_id")), str(_get(tr, "child_frame_id")), T))
    return out
