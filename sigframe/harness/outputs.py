"""Episode observers that show and keep an episode: the progress bar and the output files.

:class:`EpisodeOutputs` writes, when the episode ends (whatever its stop
reason, an interrupt included), ``metrics.json``, ``signage_map.json`` and
``.png``, ``trajectory.json`` (the robot's estimated trajectory, the true one
when the environment has truth, recognitions, goals, subgoals) and
``trajectory.png``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from ..hookspecs import hookimpl


class EpisodeOutputs:
    """Writes an episode's outputs to ``out`` when it ends; ``scorer`` adds truth to the pictures."""

    def __init__(self, out: Path, scorer=None) -> None:
        self.out = Path(out)
        self.scorer = scorer

    @hookimpl
    def sigframe_episode_end(self, episode, metrics: dict[str, Any]) -> None:
        from .viz import draw_episode

        out, agent = self.out, episode.agent
        out.mkdir(parents=True, exist_ok=True)
        (out / "metrics.json").write_text(json.dumps(metrics, ensure_ascii=False, indent=2), encoding="utf-8")
        agent.signage.ground_regions(agent.grid)
        agent.signage.write_json(out / "signage_map.json")
        agent.signage.draw(agent.grid, out / "signage_map.png")
        verdicts = [self.scorer.is_right(r) if self.scorer is not None else None for r in agent.recognitions]
        (out / "trajectory.json").write_text(
            json.dumps(
                {
                    "trajectory": agent.trajectory,
                    "true_trajectory": self.scorer.true_trajectory if self.scorer is not None else None,
                    "recognitions": [{**r.__dict__, "correct": ok} for r, ok in zip(agent.recognitions, verdicts)],
                    "goals": agent.goals.goals_log,
                    "subgoals": agent.subgoals,
                }
            ),
            encoding="utf-8",
        )
        draw_episode(episode, metrics, out / "trajectory.png", self.scorer)


class ProgressBar:
    """A rich progress bar over simulated time, with the landmarks recognised so far."""

    def __init__(self, max_sim_time_s: float) -> None:
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self.total = max_sim_time_s
        self.bar = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            TextColumn("{task.fields[info]}"),
            TimeElapsedColumn(),
            transient=False,
        )
        self.task = None

    @hookimpl
    def sigframe_episode_start(self, episode) -> None:
        self.bar.start()
        self.task = self.bar.add_task("sim time", total=self.total, info="")

    @hookimpl
    def sigframe_episode_step(self, episode, step) -> None:
        agent = episode.agent
        self.bar.update(
            self.task,
            completed=min(step.t, self.total),
            info=f"t={step.t:.0f} s, landmarks {len(agent.found)}/{len(agent.id_of_name)}",
        )

    @hookimpl
    def sigframe_episode_end(self, episode, metrics) -> None:
        self.bar.stop()
