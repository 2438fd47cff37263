"""Robot data: episodes recorded as ROS 2 MCAP bags, bags replayed through the same agent, the Gymnasium API."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO

from sigframe.config import load_config
from sigframe.errors import InputError
from sigframe.harness.run import run_episode
from sigframe.ros import messages as m
from sigframe.types import CameraIntrinsics, Pose2D

SCENE2_VENUE = REPO / "plugins" / "environments" / "sim_mall" / "data" / "scene2.venue.json"
REPLAY = REPO / "examples" / "replay.yaml"


def _replay_cfg(bag: Path, *overrides: str):
    return load_config(
        REPLAY, [f"environment.params.path={bag}", "venue.name=json", f"venue.params.path={SCENE2_VENUE}", *overrides]
    )


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """A 120 s scene2 episode, live, recorded as a ROS 2 MCAP (and its truth sidecar)."""
    root = tmp_path_factory.mktemp("bag")
    cfg = load_config(REPO / "examples" / "explore-scene2.yaml", ["run.max_sim_time_s=120"])
    metrics = run_episode(cfg, root / "live", show_progress=False, record=root / "ep.mcap")
    return root, metrics


def _landmarks(folder: Path) -> dict[str, np.ndarray]:
    doc = json.loads((folder / "signage_map.json").read_text(encoding="utf-8"))
    return {e["name"]: np.array(e["centroid"][:2]) for e in doc["landmarks"]}


def test_a_recorded_episode_replays_to_the_same_landmarks(recorded):
    root, live = recorded
    assert live["signs_recognized"] >= 2  # something to compare
    replay = run_episode(
        _replay_cfg(root / "ep.mcap", f"environment.params.truth={root / 'ep.truth.json'}"),
        root / "replay",
        show_progress=False,
    )
    assert replay["stop_reason"] == "end_of_log"
    assert replay["sim_time_s"] == pytest.approx(live["sim_time_s"], abs=0.01)
    assert replay["replay"]["frames"] == int(round(live["sim_time_s"])) + 1
    assert replay["replay"]["dropped_no_depth"] == 0 and replay["replay"]["no_scan"] == 0
    assert replay["recognized"] == live["recognized"] and replay["false_recognitions"] == live["false_recognitions"]
    a, b = _landmarks(root / "live"), _landmarks(root / "replay")
    assert set(a) == set(b)
    for name in a:
        assert np.linalg.norm(a[name] - b[name]) < 0.5, name
    assert replay["path_length_m"] == pytest.approx(live["path_length_m"], rel=0.01)


def test_the_recorded_bag_decodes_with_an_independent_reader(recorded):
    """Written with mcap_ros2, read back message by message with rosbags (another implementation)."""
    from rosbags.highlevel import AnyReader

    root, live = recorded
    topics = m.TopicMap()
    expected = {
        topics.color: m.COMPRESSED_IMAGE,
        topics.depth: m.IMAGE,
        topics.camera_info: m.CAMERA_INFO,
        topics.points: m.POINT_CLOUD2,
        topics.odom: m.ODOMETRY,
        topics.tf: m.TF_MESSAGE,
        topics.tf_static: m.TF_MESSAGE,
    }
    counts: Counter = Counter()
    with AnyReader([root / "ep.mcap"]) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == expected  # no truth in any topic
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            counts[conn.topic] += 1
            if conn.topic == topics.depth:
                assert msg.encoding == "16UC1" and msg.step == 2 * msg.width
            elif conn.topic == topics.color:
                assert m.read_color(msg, conn.msgtype, conn.topic).shape == (480, 640, 3)
            elif conn.topic == topics.points:
                assert [f.name for f in msg.fields] == ["x", "y", "z"] and msg.point_step == 12
            elif conn.topic == topics.tf_static:
                assert {t.child_frame_id for t in msg.transforms} == {"camera_color_optical_frame", "os_lidar"}
    steps = int(round(live["sim_time_s"])) + 1
    assert counts[topics.odom] == counts[topics.tf] == counts[topics.color] == steps and counts[topics.tf_static] == 1
    sidecar = json.loads((root / "ep.truth.json").read_text(encoding="utf-8"))
    assert len(sidecar["world"]["shops"]) >= 9 and len(sidecar["true_trajectory"]) == steps


@pytest.mark.parametrize("storage", ["sqlite3", "rosbag1"])
def test_sqlite3_and_ros1_bags_replay_the_same_frames(recorded, tmp_path, storage):
    from rosbags.convert import convert
    from rosbags.typesys import Stores, get_typestore

    from sigframe_plugins.environments.replay import ReplayEnvironment

    root, _ = recorded
    dst = tmp_path / ("ep.bag" if storage == "rosbag1" else "ep")
    convert(
        [root / "ep.mcap"],
        dst,
        "sqlite3",
        8,
        None,
        "file",
        None,
        get_typestore(Stores.ROS1_NOETIC) if storage == "rosbag1" else None,
        [],
        [],
        [],
        [],
    )
    first = ReplayEnvironment(ReplayEnvironment.Params(path=root / "ep.mcap"))
    other = ReplayEnvironment(ReplayEnvironment.Params(path=dst))
    try:
        a, b = first.reset(), other.reset()
        for _ in range(5):
            np.testing.assert_array_equal(a.rgb, b.rgb)
            np.testing.assert_allclose(a.depth, b.depth, equal_nan=True)
            assert a.t == pytest.approx(b.t) and a.pose == b.pose and len(a.lidar_points) == len(b.lidar_points)
            a, b = first.step(None, 1.0), other.step(None, 1.0)
        np.testing.assert_allclose(first.robot_spec().base_T_camera, other.robot_spec().base_T_camera, atol=1e-9)
    finally:
        first.close()
        other.close()


# ---------------------------------------------------------------- bad bags


def write_bag(
    path: Path,
    frames: int = 6,
    depth: bool = True,
    odom: bool = True,
    depth_offset_s: float = 0.0,
    color_encoding: str | None = None,
) -> Path:
    """A small synthetic bag with the default topics (what a robot would publish), for bad-input tests."""
    from mcap_ros2.writer import Writer

    topics, f = m.TopicMap(), m.FrameNames()
    k = CameraIntrinsics.from_hfov(64, 48, 70.0)
    rng = np.random.default_rng(0)
    schemas: dict = {}
    with open(path, "wb") as fh:
        writer = Writer(fh)

        def put(topic, msgtype, msg, t):
            if msgtype not in schemas:
                schemas[msgtype] = writer.register_msgdef(msgtype, m.message_definition(msgtype))
            writer.write_message(topic, schemas[msgtype], msg, log_time=int(t * 1e9), publish_time=int(t * 1e9))

        t0 = 100.0
        put(
            topics.tf_static,
            m.TF_MESSAGE,
            m.tf_message([m.transform(t0, f.base, f.camera, np.eye(4)), m.transform(t0, f.base, f.lidar, np.eye(4))]),
            t0,
        )
        for i in range(frames):
            t = t0 + 0.5 * i
            rgb = rng.integers(0, 255, (48, 64, 3), dtype=np.uint8)
            if color_encoding is None:
                put(topics.color, m.COMPRESSED_IMAGE, m.compressed_image(t, f.camera, rgb), t)
            else:
                put(
                    topics.color,
                    m.IMAGE,
                    {
                        "header": m.header(t, f.camera),
                        "height": 48,
                        "width": 64,
                        "encoding": color_encoding,
                        "is_bigendian": 0,
                        "step": 128,
                        "data": bytes(48 * 128),
                    },
                    t,
                )
            put(topics.camera_info, m.CAMERA_INFO, m.camera_info(t, f.camera, k), t)
            if depth:
                put(
                    topics.depth,
                    m.IMAGE,
                    m.depth_image(t + depth_offset_s, f.camera, np.full((48, 64), 2.0)),
                    t + depth_offset_s,
                )
            put(topics.points, m.POINT_CLOUD2, m.point_cloud(t, f.lidar, rng.normal(size=(100, 3))), t)
            if odom:
                put(topics.odom, m.ODOMETRY, m.odometry(t, f, Pose2D(0.1 * i, 0.0, 0.0)), t)
        writer.finish()
    return path


def _replay_env(path: Path, **params):
    from sigframe_plugins.environments.replay import ReplayEnvironment

    return ReplayEnvironment(ReplayEnvironment.Params(path=path, **params))


def test_a_good_synthetic_bag_replays(tmp_path):
    env = _replay_env(write_bag(tmp_path / "ok.mcap"))
    try:
        obs = env.reset()
        assert obs.rgb.shape == (48, 64, 3) and np.nanmax(obs.depth) == pytest.approx(2.0)
        seen = [obs.t]
        while not env.exhausted():
            seen.append(env.step(None, 0.5).t)
        assert seen[:6] == pytest.approx([0.0, 0.5, 1.0, 1.5, 2.0, 2.5])
        assert env.counts["frames"] == 6 and env.counts["dropped_no_depth"] == 0
    finally:
        env.close()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"depth": False}, "no topic for depth (/camera/camera/aligned_depth_to_color/image_raw)"),
        ({"odom": False}, "no topic for pose (/odom)"),
        ({"depth_offset_s": 0.25}, "no usable frame: 6 colour frames had no depth within 0.05 s"),
    ],
)
def test_bags_missing_a_stream_or_out_of_sync_are_refused_clearly(tmp_path, kwargs, message):
    path = write_bag(tmp_path / "bad.mcap", **kwargs)
    with pytest.raises(InputError, match="bag has:|synchronised") as err:
        env = _replay_env(path)
        try:
            env.reset()
        finally:
            env.close()
    assert message in str(err.value) and str(path) in str(err.value)


def test_an_unknown_colour_encoding_names_the_topic(tmp_path):
    env = _replay_env(write_bag(tmp_path / "yuv.mcap", color_encoding="yuv422"))
    try:
        with pytest.raises(InputError, match=r"/camera/camera/color/image_raw/compressed: colour encoding 'yuv422'"):
            env.reset()
    finally:
        env.close()


def test_truncated_and_garbage_files_end_or_fail_cleanly(tmp_path):
    good = write_bag(tmp_path / "good.mcap", frames=30)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(good.read_bytes()[: good.stat().st_size * 2 // 3])
    try:
        env = _replay_env(cut)
    except InputError as err:  # the summary is gone: refused at open, naming the file
        assert str(cut) in str(err)
    else:
        try:
            frames = 1 if env.reset() is not None else 0
            while not env.exhausted() and frames < 100:
                env.step(None, 0.5)
                frames += 1
            assert 1 <= frames < 30  # it read what is there and stopped
        finally:
            env.close()
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 8)
    with pytest.raises(InputError, match="is not a readable ROS bag"):
        _replay_env(junk)
    with pytest.raises(InputError, match="does not exist"):
        _replay_env(tmp_path / "absent.mcap")


def test_replay_needs_a_venue_section(tmp_path):
    from sigframe.episode import Episode

    cfg = load_config(REPLAY, [f"environment.params.path={write_bag(tmp_path / 'ok.mcap')}", "venue=null"])
    episode = Episode(cfg)
    try:
        with pytest.raises(InputError, match="give the config a `venue` section"):
            episode.run()
    finally:
        episode.close()


# ---------------------------------------------------------------- gymnasium


def test_the_gymnasium_environment_passes_check_env_and_runs_to_truncation():
    import gymnasium
    from gymnasium.utils.env_checker import check_env

    import sigframe.gym  # noqa: F401 - registers sigframe/SimMall-v0

    env = gymnasium.make(
        "sigframe/SimMall-v0", config=REPO / "examples" / "explore-scene1.yaml", overrides=("run.max_sim_time_s=15",)
    )
    try:
        check_env(env.unwrapped, skip_render_check=True)
        obs, info = env.reset(seed=1)
        assert env.observation_space.contains(obs) and info["t"] == 0.0
        steps, total = 0, 0.0
        while True:
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            steps, total = steps + 1, total + reward
            assert env.observation_space.contains(obs)
            if terminated or truncated:
                break
        assert truncated and not terminated and steps >= 15 and math.isfinite(total)
    finally:
        env.close()
