"""Episodes recorded as ROS 2 MCAP files (``sigframe run ... --record FILE.mcap``).

The sensor streams go in as a robot would publish them (``sigframe.ros.messages``:
colour as CompressedImage JPEG, aligned depth as 16UC1 millimetres,
CameraInfo, PointCloud2, Odometry, /tf odom -> base_link and /tf_static for
the camera and LiDAR extrinsics), written with ``mcap_ros2`` and readable by
any ROS 2 tool. Ground truth never goes in a topic: when the episode has it,
``FILE.truth.json`` beside the bag holds the world (shops, signs, floor) and
the true trajectory, for scoring a replay (``environment: replay`` with
``truth: FILE.truth.json``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..hookspecs import hookimpl
from ..ros import messages as m
from ..truth import truth_to_dict

BAG_EPOCH_S = 1_700_000_000.0  # bag time of an episode's t = 0 (a fixed epoch: recordings are reproducible)


def truth_sidecar(bag: Path) -> Path:
    return Path(bag).with_suffix(".truth.json")


class McapRecorder:
    """Writes one episode's sensor streams to a ROS 2 MCAP file, one set of messages per agent step."""

    def __init__(
        self,
        path: Path,
        topics: m.TopicMap | None = None,
        frames: m.FrameNames | None = None,
        jpeg_quality: int = 90,
        scorer=None,
    ) -> None:
        try:
            from mcap_ros2.writer import Writer
        except ImportError:
            raise ConfigError("--record needs mcap-ros2-support: pip install mcap mcap-ros2-support") from None
        self.path = Path(path)
        if self.path.suffix != ".mcap":
            raise ConfigError(f"--record {self.path}: a ROS 2 MCAP file must end in .mcap")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.topics, self.frames = topics or m.TopicMap(), frames or m.FrameNames()
        self.jpeg_quality = jpeg_quality
        self.scorer = scorer
        self._file = open(self.path, "wb")
        self._writer = Writer(self._file)
        self._schemas: dict[str, Any] = {}
        self._sequence = 0
        self.messages = 0

    def _write(self, topic: str, msgtype: str, message: dict[str, Any], t: float) -> None:
        schema = self._schemas.get(msgtype)
        if schema is None:
            schema = self._schemas[msgtype] = self._writer.register_msgdef(msgtype, m.message_definition(msgtype))
        ns = int(round((BAG_EPOCH_S + t) * 1e9))
        self._writer.write_message(topic, schema, message, log_time=ns, publish_time=ns, sequence=self._sequence)
        self._sequence += 1
        self.messages += 1

    @hookimpl
    def sigframe_episode_start(self, episode) -> None:
        robot, f, t0 = episode.robot, self.frames, BAG_EPOCH_S
        static = m.tf_message(
            [
                m.transform(t0, f.base, f.camera, robot.base_T_camera),
                m.transform(t0, f.base, f.lidar, robot.base_T_lidar),
            ]
        )
        self._write(self.topics.tf_static, m.TF_MESSAGE, static, 0.0)

    @hookimpl
    def sigframe_episode_step(self, episode, step) -> None:
        obs, topics, f = step.obs, self.topics, self.frames
        t, bag_t = obs.t, BAG_EPOCH_S + obs.t
        if obs.rgb is not None:
            self._write(
                topics.color, m.COMPRESSED_IMAGE, m.compressed_image(bag_t, f.camera, obs.rgb, self.jpeg_quality), t
            )
            self._write(topics.camera_info, m.CAMERA_INFO, m.camera_info(bag_t, f.camera, obs.intrinsics), t)
        if obs.depth is not None:
            self._write(topics.depth, m.IMAGE, m.depth_image(bag_t, f.camera, obs.depth), t)
        if obs.lidar_points is not None:
            self._write(topics.points, m.POINT_CLOUD2, m.point_cloud(bag_t, f.lidar, obs.lidar_points), t)
        self._write(topics.odom, m.ODOMETRY, m.odometry(bag_t, f, obs.pose), t)
        self._write(topics.tf, m.TF_MESSAGE, m.tf_message([m.transform(bag_t, f.odom, f.base, obs.pose.matrix())]), t)

    @hookimpl
    def sigframe_episode_end(self, episode, metrics) -> None:
        self._writer.finish()
        self._file.close()
        if episode.truth is None:
            return
        doc = {
            "bag": self.path.name,
            "bag_epoch_s": BAG_EPOCH_S,
            "world": truth_to_dict(episode.truth.truth()),
            "true_trajectory": self.scorer.true_trajectory if self.scorer is not None else None,
            "note": "ground truth of a simulated episode, for scoring its replay; never in the sensor topics",
        }
        truth_sidecar(self.path).write_text(json.dumps(doc, ensure_ascii=False), encoding="utf-8")
