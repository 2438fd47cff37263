"""One episode of Algorithm 1: an environment, the agent, and the observers that watch them.

:class:`Episode` builds every stage from a validated config, hands the
environment's :class:`~sigframe.types.RobotSpec` to each, and runs the agent
until it stops. Observers (the scorer, the progress bar, the Rerun recorder,
the output writers, any plugin) see the episode through the
``sigframe_episode_*`` hooks; the loop does not know them.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable
from typing import Any

import pluggy

from .agent import AgentParts, SignageAgent
from .config import PipelineConfig
from .errors import ConfigError
from .registry import Kind, default_registry, make_plugin_manager
from .types import RobotSpec

log = logging.getLogger(__name__)

REQUIRED = (
    Kind.ENVIRONMENT,
    Kind.MAPPER,
    Kind.FRONTIER_DETECTOR,
    Kind.SPOTTER,
    Kind.RECOGNIZER,
    Kind.FUSION,
    Kind.ROUTE,
    Kind.ALIGNER,
    Kind.PLANNER,
    Kind.PATH_PLANNER,
)
END_OF_LOG = "end_of_log"
EPISODE_HOOKS = ("sigframe_episode_start", "sigframe_episode_step", "sigframe_episode_metrics", "sigframe_episode_end")
INTERRUPTED = "interrupted"


class Episode:
    """One run of the agent in the config's environment, observed through the episode hooks.

    ``observers``: objects with ``@hookimpl`` methods for this episode only;
    installed plugins that implement episode hooks observe every episode.
    """

    def __init__(self, cfg: PipelineConfig, observers: Iterable[object] = ()) -> None:
        require_sections(cfg, "`sigframe run`")
        self.cfg = cfg
        self.env = cfg.components[Kind.ENVIRONMENT].build()
        try:
            self.robot = self.env.robot_spec()
            self.agent = build_agent(cfg, self.robot)
        except BaseException:
            self.env.close()
            raise
        self.truth = self.env.ground_truth()  # for observers that score; the agent never sees it
        self.hooks = _episode_hooks(observers)
        self.metrics: dict[str, Any] | None = None
        self._stop_request: str | None = None

    def request_stop(self, reason: str = INTERRUPTED) -> None:
        """End the episode after the current step, as if it had stopped by itself (signal handlers call this)."""
        self._stop_request = reason

    def run(self) -> dict[str, Any]:
        """Run the agent until it stops; the metrics (the agent's, plus what observers add)."""
        run = self.cfg.run
        wall0 = time.perf_counter()
        obs = self.env.reset(run.seed)
        self.agent.start(self.venue_map(), seed=run.seed)
        self.hooks.sigframe_episode_start(episode=self)
        while True:
            step = self.agent.step(obs)
            if step.stop is None and self._stop_request is not None:
                step.stop, step.command = self._stop_request, None
            self.hooks.sigframe_episode_step(episode=self, step=step)
            if step.stop is not None:
                stop = step.stop
                break
            obs = self.env.step(step.command, run.step_s)
            if self.env.exhausted():  # a log at its end: the last observation was the last step
                stop = END_OF_LOG
                break
        metrics = {**self.agent.metrics(stop, time.perf_counter() - wall0), **self.env.episode_metrics()}
        for extra in reversed(self.hooks.sigframe_episode_metrics(episode=self, metrics=dict(metrics))):
            metrics.update(extra or {})
        self.metrics = metrics
        self.hooks.sigframe_episode_end(episode=self, metrics=metrics)
        return metrics

    def venue_map(self):
        """The config's ``venue`` section if it has one (a photo of the mall's directory), else the environment's."""
        if Kind.VENUE in self.cfg.components:
            return self.cfg.components[Kind.VENUE].build(self.robot).read()
        return self.env.venue_map()

    def close(self) -> None:
        self.env.close()


def require_sections(cfg: PipelineConfig, what: str) -> None:
    """A ConfigError naming the sections of Algorithm 1's stages that ``cfg`` lacks, if any."""
    missing = [k.value for k in REQUIRED if k not in cfg.components]
    if missing:
        raise ConfigError(f"{cfg.source}: {what} needs sections: {', '.join(missing)}")


def build_agent(cfg: PipelineConfig, robot: RobotSpec) -> SignageAgent:
    """A fresh agent with every stage of ``cfg`` built for ``robot`` (the environment's spec)."""
    c = cfg.components
    generator = c[Kind.GENERATOR].build(robot) if Kind.GENERATOR in c else None
    parts = AgentParts(
        mapper=c[Kind.MAPPER].build(robot),
        frontier_detector=c[Kind.FRONTIER_DETECTOR].build(robot),
        spotter=c[Kind.SPOTTER].build(robot),
        generator=generator,
        recognizer=c[Kind.RECOGNIZER].build(robot),
        fusion=c[Kind.FUSION].build(robot),
        route_planner=c[Kind.ROUTE].build(robot),
        aligner=c[Kind.ALIGNER].build(robot),
        planner=c[Kind.PLANNER].build(robot),
        path_planner=c[Kind.PATH_PLANNER].build(robot),
    )
    return SignageAgent(parts, cfg.run, cfg.control, robot)


def _episode_hooks(observers: Iterable[object]) -> pluggy.HookRelay:
    """A hook relay over the installed plugins that observe episodes and this episode's observers."""
    pm = make_plugin_manager()
    for label, module in default_registry().plugins:
        if any(hasattr(module, name) for name in EPISODE_HOOKS):
            pm.register(module, name=label)
    for observer in observers:
        pm.register(observer)
    return pm.hook
