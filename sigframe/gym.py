"""Gymnasium interface: ``gymnasium.make("sigframe/SimMall-v0", config=...)`` after ``import sigframe.gym``.

(or ``gymnasium.make("sigframe.gym:sigframe/SimMall-v0", ...)``, which imports it.) A policy drives the
simulated mall with (v, omega) commands; the signage understanding of the config
(spotter, fusion, recognizer, venue-map alignment) runs on every observation
and pays the reward. Needs ``pip install 'sigframe[gym]'``.

- observation: ``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres (0 where
  there is no return), ``lidar`` (N, 3) float32 points in the LiDAR frame with
  ``lidar_valid`` (N,) marking the real ones (a scan has at most N =
  channels x azimuth steps), ``pose`` (x, y, yaw) from odometry; a dropped frame
  or scan is all zeros;
- action: ``[v, omega]`` within the robot's ``v_max`` and ``omega_max``, held
  for ``run.step_s``;
- reward (``reward=``): ``"correct"`` (default) 1 per venue-map landmark
  grounded for the first time at its right sign (the scorer's rule: right
  name within 10 m, from the simulator's truth; a name first taken from
  another shop's sign earns it when a better view moves it to its own),
  ``"recognised"`` 1 per first recognition whether right or not,
  ``"wrong-penalised"`` as ``"correct"`` and -1 per grounding at a wrong sign;
- ``terminated`` when every venue-map landmark is recognised, ``truncated`` at
  ``run.max_sim_time_s``; ``info``: time, new recognitions, the aligned next
  landmark (``subgoal``) and the landmarks found so far.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, ClassVar

import gymnasium
import numpy as np
from gymnasium import spaces

from .config import PipelineConfig, load_config, resolve_config
from .episode import build_agent, require_sections
from .errors import ConfigError
from .harness.scoring import recognition_is_right
from .registry import Kind
from .types import VelocityCommand

ENV_ID = "sigframe/SimMall-v0"
DEFAULT_CONFIG = Path(__file__).resolve().parents[1] / "examples" / "explore-scene2.yaml"
REWARDS = ("correct", "recognised", "wrong-penalised")


class SimMallEnv(gymnasium.Env):
    """The simulated mall as a Gymnasium environment (velocity actions, signage-recognition rewards)."""

    metadata: ClassVar[dict] = {"render_modes": ["rgb_array"], "render_fps": 1}

    def __init__(
        self,
        config: str | Path | dict | PipelineConfig = DEFAULT_CONFIG,
        overrides: tuple[str, ...] = (),
        reward: str = "correct",
        render_mode: str | None = None,
    ) -> None:
        if reward not in REWARDS:
            raise ConfigError(f"reward={reward!r}: choose one of {', '.join(REWARDS)}")
        if isinstance(config, PipelineConfig):
            self.cfg = config
        elif isinstance(config, dict):
            self.cfg = resolve_config(config, source="gymnasium config")
        else:
            self.cfg = load_config(config, overrides)
        require_sections(self.cfg, "the gymnasium environment")
        if self.cfg.components[Kind.ENVIRONMENT].info.name != "sim-mall":
            raise ConfigError(
                f"{self.cfg.source}: {ENV_ID} wraps the sim-mall environment, not "
                f"{self.cfg.components[Kind.ENVIRONMENT].info.name!r}"
            )
        self.reward_mode, self.render_mode = reward, render_mode
        self.sim = self.cfg.components[Kind.ENVIRONMENT].build()
        self.robot = self.sim.robot_spec()
        truth = self.sim.ground_truth()
        if reward != "recognised" and truth is None:
            raise ConfigError(f"reward={reward!r} needs an environment with ground truth; use reward='recognised'")
        self._truth = truth
        k = self.robot.intrinsics
        lidar, depth_max = self.sim.params.lidar, self.sim.params.camera.depth_max_m  # sizes of the spaces
        self.lidar_points = lidar.channels * lidar.azimuth_steps
        max_range = lidar.max_range_m
        self.observation_space = spaces.Dict(
            {
                "rgb": spaces.Box(0, 255, (k.height, k.width, 3), np.uint8),
                "depth": spaces.Box(0.0, float(depth_max), (k.height, k.width), np.float32),
                "lidar": spaces.Box(-float(max_range), float(max_range), (self.lidar_points, 3), np.float32),
                "lidar_valid": spaces.MultiBinary(self.lidar_points),
                "pose": spaces.Box(np.array([-1e5, -1e5, -np.pi]), np.array([1e5, 1e5, np.pi]), dtype=np.float64),
            }
        )
        r = self.robot
        self.action_space = spaces.Box(
            np.array([-r.v_max, -r.omega_max], np.float32),
            np.array([r.v_max, r.omega_max], np.float32),
            dtype=np.float32,
        )
        self.agent = None
        self._obs = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        run_seed = self.cfg.run.seed if seed is None else int(seed)
        self._obs = self.sim.reset(run_seed)
        self.agent = build_agent(self.cfg, self.robot)
        self._rewarded: set[str] = set()  # names already paid for at their right sign
        self.agent.start(self.sim.venue_map(), seed=run_seed)
        step = self.agent.perceive(self._obs)
        return self._observation(self._obs), self._info(step)

    def step(self, action):
        if self.agent is None:
            raise RuntimeError("call reset() before step()")
        a = np.clip(np.asarray(action, np.float64).reshape(2), self.action_space.low, self.action_space.high)
        self._obs = self.sim.step(VelocityCommand(float(a[0]), float(a[1])), self.cfg.run.step_s)
        step = self.agent.perceive(self._obs)
        reward = sum(self._reward(r) for r in step.recognitions)
        terminated = self.agent.all_landmarks_found()
        truncated = bool(self._obs.t >= self.cfg.run.max_sim_time_s - 1e-9) and not terminated
        return self._observation(self._obs), float(reward), terminated, truncated, self._info(step)

    def _reward(self, recognition) -> float:
        if self.reward_mode == "recognised":
            return 0.0 if recognition.regrounded else 1.0
        if not recognition_is_right(self._truth.truth(), recognition.name, recognition.centroid):
            return -1.0 if self.reward_mode == "wrong-penalised" else 0.0
        if recognition.name in self._rewarded:
            return 0.0
        self._rewarded.add(recognition.name)
        return 1.0

    def _observation(self, obs) -> dict[str, np.ndarray]:
        space = self.observation_space
        rgb = obs.rgb if obs.rgb is not None else np.zeros(space["rgb"].shape, np.uint8)
        depth = np.zeros(space["depth"].shape, np.float32)
        if obs.depth is not None:
            depth = np.nan_to_num(obs.depth.astype(np.float32), nan=0.0).clip(0, space["depth"].high.flat[0])
        lidar = np.zeros((self.lidar_points, 3), np.float32)
        valid = np.zeros(self.lidar_points, np.int8)
        if obs.lidar_points is not None:
            pts = obs.lidar_points[: self.lidar_points].astype(np.float32)
            lidar[: len(pts)] = np.clip(pts, space["lidar"].low[0], space["lidar"].high[0])
            valid[: len(pts)] = 1
        pose = np.array([obs.pose.x, obs.pose.y, obs.pose.yaw], np.float64)
        return {"rgb": rgb, "depth": depth, "lidar": lidar, "lidar_valid": valid, "pose": pose}

    def _info(self, step) -> dict[str, Any]:
        return {
            "t": step.t,
            "recognised": [r.name for r in step.recognitions],
            "found": sorted(self.agent.venue.landmark(i).name for i in self.agent.found),
            "subgoal": None if step.subgoal is None else [float(v) for v in step.subgoal],
        }

    def render(self):
        return None if self._obs is None or self._obs.rgb is None else self._obs.rgb

    def close(self) -> None:
        self.sim.close()


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="sigframe.gym:SimMallEnv")
