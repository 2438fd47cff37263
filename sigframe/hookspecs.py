"""pluggy hook specifications of sigframe.

A plugin is any module named by an entry point in the ``sigframe`` group (or
registered on the plugin manager directly) that implements these hooks::

    from sigframe import hookimpl

    @hookimpl
    def sigframe_register_components(registry):
        registry.add(MyRecognizer)

This is the pattern of tox's ``tox_register_tox_env(register)``: hooks hand
classes to a typed registry instead of returning loose objects.

The episode hooks let a plugin watch an episode without touching the loop: the
progress bar, the Rerun recorder, the scorer and the output writers are such
observers. An observer is a module (entry point) or an object registered for
one episode (``Episode(cfg, observers=[...])``) with ``@hookimpl`` methods::

    class StepLogger:
        @hookimpl
        def sigframe_episode_step(self, episode, step):
            print(step.t, step.goal)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import pluggy

if TYPE_CHECKING:
    from .agent import AgentStep
    from .episode import Episode
    from .registry import ComponentRegistry

PROJECT_NAME = "sigframe"
ENTRY_POINT_GROUP = "sigframe"

hookspec = pluggy.HookspecMarker(PROJECT_NAME)
hookimpl = pluggy.HookimplMarker(PROJECT_NAME)


@hookspec
def sigframe_register_components(registry: ComponentRegistry) -> None:
    """Add component classes to ``registry`` with ``registry.add(cls)``."""


@hookspec
def sigframe_episode_start(episode: Episode) -> None:
    """The environment is reset and the agent prepared (priors built, route planned); nothing has moved."""


@hookspec
def sigframe_episode_step(episode: Episode, step: AgentStep) -> None:
    """One step of Algorithm 1 is decided (``step``: what the agent perceived and chose), before it is executed."""


@hookspec
def sigframe_episode_metrics(episode: Episode, metrics: dict[str, Any]) -> dict[str, Any] | None:
    """More metrics for the finished episode (``metrics``: the agent's own, truth-free ones); merged in."""


@hookspec
def sigframe_episode_end(episode: Episode, metrics: dict[str, Any]) -> None:
    """The episode is over (any stop reason, an interrupt included); ``metrics`` is final: write outputs here."""
