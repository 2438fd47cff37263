"""How the agent's recognizer ranks one name on the sign instances it holds, step by step (simulated).

    python benchmarks/recognition_probe.py examples/open-world/scene2-mall.yaml --name 川濃 \
        --method ours-open-world-disagree --seed 0 --start 0 --from 142 --to 158

Runs the episode (runs are deterministic by seed) up to ``--to`` s and prints, at every step from ``--from``
on that sees text, each fused instance whose top three matches hold the name: the top three with their
scores, the name's calibration features where the recognizer is a calibrated retrieval one (s, margin over
the best competitor, edit similarity [, confident disagreement]) and the instance's first readings. It is
how a landmark seen well and not taken (``sigframe bench misses``) is traced to the score that kept it out.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sigframe.cli import load_method_config
from sigframe.episode import Episode
from sigframe.hookspecs import hookimpl


class RecognitionProbe:
    """An episode plugin that prints the ranks of ``name`` on the agent's fused instances in a time window."""

    def __init__(self, name: str, start_s: float, stop_s: float, readings: int = 8) -> None:
        self.name, self.start_s, self.stop_s, self.readings = name, start_s, stop_s, readings

    def _features(self, recognizer, evidence) -> tuple[float, ...] | None:
        from sigframe_plugins.recognizers import RetrievalRecognizer, _Scorer

        if not isinstance(recognizer, RetrievalRecognizer) or recognizer.calibration is None:
            return None
        scorer = _Scorer(recognizer.pool, recognizer.background_pool, recognizer.params)
        return scorer.features(evidence).get(self.name)

    @hookimpl
    def sigframe_episode_step(self, episode, step):
        if self.start_s <= step.t <= self.stop_s and step.regions:
            recognizer = episode.agent.parts.recognizer
            for instance in episode.agent.parts.fusion.instances:
                evidence = instance.evidence()
                top = recognizer.rank(evidence, None)[:3]
                if not any(m.name == self.name for m in top):
                    continue
                features = self._features(recognizer, evidence)
                print(
                    f"t={step.t:.0f} s instance {instance.id}:",
                    ", ".join(f"{m.name} {m.score:.3f}" for m in top),
                    "| features " + " ".join(f"{x:.3f}" for x in features) if features else "",
                    "| readings " + ", ".join(f"{t!r} {c:.2f}" for t, c in evidence.texts[: self.readings]),
                    flush=True,
                )
        if step.t >= self.stop_s:
            episode.request_stop("probe")


def add_episode_arguments(ap: argparse.ArgumentParser, name_help: str) -> None:
    """The probes' arguments that pick the episode: CONFIG, --name, --method, --seed, --start and --set."""
    ap.add_argument("config", type=Path, help="an episode config (a venue of examples/open-world/)")
    ap.add_argument("--name", required=True, help=name_help)
    ap.add_argument("--method", default=None, help="a method preset (sigframe methods)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--start", type=int, default=0, help="environment.params.robot.start_choice")
    ap.add_argument("--set", dest="overrides", action="append", default=[], help="KEY=VALUE config override")


def episode_config(args: argparse.Namespace):
    """The config of the episode :func:`add_episode_arguments`' arguments pick."""
    overrides = (f"run.seed={args.seed}", f"environment.params.robot.start_choice={args.start}", *args.overrides)
    return load_method_config(args.config, args.method, overrides)


def run_probe(doc: str, make_probe, argv: list[str] | None = None) -> None:
    """The probes' command line: run the episode of CONFIG as a method, seed and start, with the episode plugin
    ``make_probe(name, from_s, to_s)`` watching it (benchmarks/goal_probe.py shares it)."""
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    add_episode_arguments(ap, "the venue map's name to follow")
    ap.add_argument("--from", dest="start_s", type=float, default=0.0, help="simulated s to start printing")
    ap.add_argument("--to", dest="stop_s", type=float, required=True, help="simulated s to stop the episode")
    args = ap.parse_args(argv)
    episode = Episode(episode_config(args), [make_probe(args.name, args.start_s, args.stop_s)])
    try:
        episode.run()
    finally:
        episode.close()


if __name__ == "__main__":
    run_probe(__doc__, RecognitionProbe)
