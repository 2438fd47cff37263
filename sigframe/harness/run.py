"""``sigframe run``: one episode with the scorer, the outputs, a progress bar and an optional Rerun recording."""

from __future__ import annotations

import json
import logging
import signal
import sys
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ..config import PipelineConfig
from ..episode import INTERRUPTED, Episode
from ..errors import InputError
from .outputs import EpisodeOutputs, ProgressBar
from .provenance import provenance
from .scoring import EpisodeScorer

log = logging.getLogger(__name__)

SIGNAL_EXIT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


def prepare_out_dir(out: Path) -> Path:
    """``out`` as a folder to write into: created if absent; a clear error if it is a file."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise InputError(f"--out {out}: a parent of it is a file, not a folder") from None
    return out


def run_episode(
    cfg: PipelineConfig,
    out: Path,
    show_progress: bool = True,
    rerun: Path | None = None,
    observers: Iterable[object] = (),
    handle_signals: bool = False,
    record: Path | None = None,
) -> dict[str, Any]:
    """Run one episode and write its outputs to ``out`` (see :class:`EpisodeOutputs`), also when interrupted,
    with ``config.resolved.yaml`` and ``provenance.json`` (the code, packages and CPU it ran on) beside them.

    ``rerun``: also record the episode to this .rrd file; ``record``: its sensor
    streams to this ROS 2 .mcap file (and its truth beside it). ``handle_signals``:
    the first SIGINT or SIGTERM ends the episode cleanly after the current step
    (``stop_reason: interrupted``, every output written, ``metrics["signal"]``
    names it); a second one exits at once.
    """
    out = prepare_out_dir(out)
    (out / "config.resolved.yaml").write_text(cfg.to_yaml(), encoding="utf-8")
    (out / "provenance.json").write_text(json.dumps(provenance(), indent=1), encoding="utf-8")
    scorer = EpisodeScorer()
    watchers: list[object] = [scorer, EpisodeOutputs(out, scorer), *observers]
    if show_progress:
        watchers.append(ProgressBar(cfg.run.max_sim_time_s))
    if rerun is not None:
        from .recording import RerunRecorder

        watchers.append(RerunRecorder(rerun, scorer=scorer))
    if record is not None:
        from .bag_recording import McapRecorder

        watchers.append(McapRecorder(record, scorer=scorer))
    with _stop_on_signals(handle_signals) as interrupt:
        episode = Episode(cfg, observers=watchers)
        try:
            interrupt.episode = episode
            if interrupt.received:  # arrived while the world and the components were being built
                episode.request_stop(INTERRUPTED)
            log.info("episode started: %s, seed %d", cfg.source, cfg.run.seed)
            metrics = episode.run()
        finally:
            episode.close()
            for watcher in watchers:  # a failed episode must not leave the terminal in the bar's state
                if isinstance(watcher, ProgressBar):
                    watcher.bar.stop()
    if interrupt.received:
        metrics["signal"] = interrupt.received[0].name
    return metrics


class _Interrupt:
    """The signals received so far and the episode they stop."""

    def __init__(self) -> None:
        self.received: list[signal.Signals] = []
        self.episode: Episode | None = None

    def __call__(self, signum, frame) -> None:
        sig = signal.Signals(signum)
        if self.received:  # the second one: leave now
            sys.stderr.write(f"\nsigframe: {sig.name} again, exiting without writing outputs\n")
            raise SystemExit(SIGNAL_EXIT_STATUS[sig])
        self.received.append(sig)
        sys.stderr.write(
            f"\nsigframe: {sig.name}: ending the episode after this step and writing its outputs "
            "(again to exit at once)\n"
        )
        if self.episode is not None:
            self.episode.request_stop(INTERRUPTED)


@contextmanager
def _stop_on_signals(enabled: bool) -> Iterator[_Interrupt]:
    interrupt = _Interrupt()
    if not enabled:
        yield interrupt
        return
    previous = {sig: signal.signal(sig, interrupt) for sig in SIGNAL_EXIT_STATUS}
    try:
        yield interrupt
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
