"""The agent of Algorithm 1: what the robot decides from what it senses.

It sees observations, the venue map and its :class:`~sigframe.types.RobotSpec`,
never ground truth, so the same agent runs in the simulator, on a recorded bag
and on a robot. :class:`~sigframe.episode.Episode` drives it; the harness
scores it.

- ``core``: :class:`SignageAgent`, one call of :meth:`SignageAgent.step` per
  observation: mapping, signage understanding, alignment, next best pose.
- ``goals``: :class:`GoalKeeper`, committing to, giving up on and replacing
  goals, and the stop reasons ``explored`` and ``stuck``.
- ``viewpoints``: viewpoints of sign candidates (exploitation, paper IV-C).
"""

from .core import AgentParts, AgentStep, Recognition, SignageAgent
from .goals import GoalKeeper
from .viewpoints import place_viewpoint

__all__ = ["AgentParts", "AgentStep", "GoalKeeper", "Recognition", "SignageAgent", "place_viewpoint"]
