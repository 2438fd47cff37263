"""Why a sign candidate's viewpoint was not driven to: the goal chosen instead, replanning by replanning
(simulated).

    python benchmarks/goal_probe.py examples/open-world/procedural-a.yaml --name 鳳仔 \
        --method ours-open-world-disagree --seed 0 --start 0 --from 160 --to 970

Runs the episode (runs are deterministic by seed) up to ``--to`` s and prints, at every replanning from
``--from`` on where a viewpoint of a text instance best matched to the name is a candidate: the goal the
planner chose (kind, utility, distance), and each such viewpoint's s_v, distance and Eq. 4 utility (with the
hysteresis gain when the planner gives viewpoints one). It is how a candidate that waits hundreds of seconds
for a closer look (a landmark found long after its sign was first seen) is traced to the goals that beat it.
"""

from __future__ import annotations

import math

import numpy as np
from recognition_probe import run_probe  # beside this file: the probes share their command line

from sigframe.hookspecs import hookimpl


class GoalProbe:
    """An episode plugin that prints, at each replanning in a time window, the chosen goal and the viewpoints
    of the text instances whose best match is ``name``."""

    def __init__(self, name: str, start_s: float, stop_s: float) -> None:
        self.name, self.start_s, self.stop_s = name, start_s, stop_s

    @hookimpl
    def sigframe_episode_step(self, episode, step):
        agent = episode.agent
        if self.start_s <= step.t <= self.stop_s and step.replanned:
            named = {i.id: i for i in agent.parts.fusion.instances if i.best_name == self.name}
            candidates = [v for v in step.candidate_viewpoints if v.instance_id in named]
            if candidates:
                pose = step.obs.pose
                p = np.array([pose.x, pose.y])
                goal = step.goal
                planner = agent.parts.planner
                chosen = (
                    "none"
                    if goal is None
                    else f"{goal.kind} {goal.ref} U={goal.utility:.2f} d={math.dist(p, goal.xy):.1f}"
                )
                shown = []
                for v in candidates:
                    d = math.dist(p, (v.pose.x, v.pose.y))
                    u = planner.viewpoint_utility(p, v) if hasattr(planner, "viewpoint_utility") else float("nan")
                    c = named[v.instance_id].centroid
                    shown.append(f"#{v.instance_id} at ({c[0]:.1f},{c[1]:.1f}) s_v={v.score:.3f} d={d:.1f} U={u:.2f}")
                found = self.name in agent.signage.entries
                print(
                    f"t={step.t:.0f} robot=({p[0]:.1f},{p[1]:.1f}) g={agent.next_id} found={found} | chosen {chosen}"
                    f" | {'; '.join(shown)} | frontiers {len(step.frontiers)}",
                    flush=True,
                )
        if step.t >= self.stop_s:
            episode.request_stop("probe")


if __name__ == "__main__":
    run_probe(__doc__, GoalProbe)
