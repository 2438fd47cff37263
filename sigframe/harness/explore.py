"""Exploration sweeps (paper V-C, Tables III-IV, Figs. 6-7): methods x venues x start points x seeds.

A *venue* is a config file; a *method* is a label plus ``--set`` overrides
applied to every venue config (``ours``, ``rrt-exploration:
planner.name=rrt-exploration``, ``beta=3: planner.params.beta=3``), so the
compared methods differ only in plugin names and params. Every trial is one
episode in its own process (local pool or Ray), written to
``OUT/trials/<method>/<venue>/start<k>/seed<s>/``. A trial whose episode
finished (its ``metrics.json`` is readable and not ``interrupted``) is not run
again, so an interrupted sweep resumes; a trial that crashes leaves
``error.txt`` and the sweep goes on.

Outputs: ``results.json`` (every trial), ``table.md`` (the paper's layout:
coverage "mean +/- std / N", time per sign "mean +/- std", and the time to the
last sign as a ratio to the oracle tour), ``progress.png`` (Fig. 7 curves) and
``trajectories.png`` (Fig. 6: one episode per venue and method).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import statistics
import traceback
from collections import Counter
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..episode import INTERRUPTED
from ..errors import ConfigError
from ..truth import require_truth
from .methods import Method

log = logging.getLogger(__name__)

EXECUTORS = ("local", "ray")
DEFAULT_START_PARAM = "environment.params.robot.start_choice"  # the simulated mall's start points


@dataclass(frozen=True)
class Trial:
    config: Path
    venue: str
    method: str
    start: int
    seed: int
    overrides: tuple[str, ...]
    out: Path
    start_param: str | None = DEFAULT_START_PARAM

    @property
    def key(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "venue": self.venue,
            "start": self.start,
            "seed": self.seed,
            "out": str(self.out),
        }

    def episode_overrides(self) -> list[str]:
        start = [f"{self.start_param}={self.start}"] if self.start_param else []
        return [*self.overrides, f"run.seed={self.seed}", *start]


def plan_trials(
    configs: list[Path],
    methods: list[Method],
    starts: int,
    trials: int,
    out: Path,
    overrides: tuple[str, ...] = (),
    start_param: str | None = DEFAULT_START_PARAM,
) -> list[Trial]:
    """Every (method, venue, start point, seed) trial; ``start_param`` is the config key that picks a start point
    (the simulated mall's ``robot.start_choice``; None for environments without start points, with one start)."""
    if starts > 1 and not start_param:
        raise ConfigError(f"{starts} start points need a start parameter (--start-param KEY)")
    venues = [c.stem for c in configs]
    if len(set(venues)) != len(venues):
        raise ConfigError(f"venue configs must have distinct file names, got {', '.join(map(str, configs))}")
    if len({m.label for m in methods}) != len(methods):
        raise ConfigError(f"method labels must be distinct, got {', '.join(m.label for m in methods)}")
    return [
        Trial(
            cfg,
            cfg.stem,
            m.label,
            k,
            s,
            (*overrides, *m.overrides),
            out / "trials" / m.label / cfg.stem / f"start{k}" / f"seed{s}",
            start_param,
        )
        for m in methods
        for cfg in configs
        for k in range(starts)
        for s in range(trials)
    ]


def run_trial(trial: Trial) -> dict[str, Any]:
    """Run one trial (in a worker); its metrics and the oracle tour of its start, or its error."""
    from ..config import load_config
    from .run import run_episode

    cached = _cached_result(trial)
    if cached is not None:
        return cached
    trial.out.mkdir(parents=True, exist_ok=True)
    try:
        cfg = load_config(trial.config, trial.episode_overrides())
        oracle = shared_oracle(cfg, trial.out.parents[4] / "oracles")  # OUT/trials/<method>/<venue>/start<k>/seed<s>
        (trial.out / "oracle.json").write_text(json.dumps(oracle, ensure_ascii=False, indent=1), encoding="utf-8")
        metrics = run_episode(cfg, trial.out, show_progress=False)
        return {**trial.key, "status": "ok", "metrics": metrics, "oracle": oracle}
    except Exception as err:  # a crashing trial must not stop the sweep
        (trial.out / "error.txt").write_text(traceback.format_exc(), encoding="utf-8")
        return {**trial.key, "status": "error", "error": f"{type(err).__name__}: {err}"}


def finished_metrics(folder: Path) -> dict[str, Any] | None:
    """A trial folder's metrics if its episode finished; None for none, an interrupted or an unreadable one (rerun)."""
    try:
        metrics = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError) as err:
        log.warning("%s/metrics.json unreadable (%s): the trial runs again", folder, err)
        return None
    if not isinstance(metrics, dict) or metrics.get("stop_reason") in (None, INTERRUPTED):
        return None
    return metrics


def shared_oracle(cfg, folder: Path) -> dict[str, Any]:
    """The oracle tour, computed once for every trial with the same environment, seed and view distance.

    Compared methods share their venue and start, so this saves building the
    environment again in each of their trials."""
    from ..registry import Kind

    env = cfg.components[Kind.ENVIRONMENT]
    key = json.dumps(
        [env.info.name, env.params.model_dump(mode="json"), cfg.run.seed, cfg.run.viewpoint_distance_m],
        sort_keys=True,
        default=str,
    )
    path = folder / f"{hashlib.sha256(key.encode()).hexdigest()[:16]}.json"
    if path.exists():
        return json.loads(path.read_text(encoding="utf-8"))
    oracle = oracle_of(cfg)
    folder.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp")
    tmp.write_text(json.dumps(oracle, ensure_ascii=False, indent=1), encoding="utf-8")
    os.replace(tmp, path)  # parallel workers may race; each writes a whole file
    return oracle


@dataclass(frozen=True)
class WorldOfConfig:
    """What scoring reads of a config's environment after its reset: the truth, the robot's true start pose,
    the robot's spec and the venue map's names."""

    truth: Any
    start: Any
    robot: Any
    names: frozenset[str]


def world_of(cfg, what: str) -> WorldOfConfig:
    """Build the config's environment, reset it with the run's seed, read what scoring needs, close it;
    ``what`` names the reader in the error an environment without ground truth gives."""
    from ..registry import Kind

    env = cfg.components[Kind.ENVIRONMENT].build()
    try:
        env.reset(cfg.run.seed)
        provider = require_truth(env, what)
        return WorldOfConfig(provider.truth(), provider.true_pose(), env.robot_spec(), frozenset(env.venue_map().names))
    finally:
        env.close()


def oracle_of(cfg) -> dict[str, Any]:
    """The oracle tour of the config's environment from its start pose."""
    from .oracle import oracle_tour

    world = world_of(cfg, "the oracle tour")
    return oracle_tour(
        world.truth,
        world.start,
        {s.name for s in world.truth.shops} & world.names,
        speed_mps=world.robot.v_max,
        view_distance_m=cfg.run.viewpoint_distance_m,
        robot_radius_m=world.robot.radius_m,
    ).as_dict()


def _read_json(path: Path):
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


def _cached_result(trial: Trial) -> dict[str, Any] | None:
    """A finished trial's result as a sweep reports it, from its folder; None if it has not finished."""
    metrics = finished_metrics(trial.out)
    if metrics is None:
        return None
    return {**trial.key, "status": "cached", "metrics": metrics, "oracle": _read_json(trial.out / "oracle.json")}


def measured_trials(plan: list[Trial]) -> list[dict[str, Any]]:
    """The finished trials of a plan, run none: a report of the cells measured so far."""
    return [r for r in map(_cached_result, plan) if r is not None]


def run_sweep(
    plan: list[Trial],
    workers: int = 1,
    executor: str = "local",
    address: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[dict[str, Any]]:
    """Run every trial; results in plan order whatever order they finished in."""
    if executor not in EXECUTORS:
        raise ConfigError(f"unknown executor {executor!r}; choose one of {', '.join(EXECUTORS)}")
    results: list[dict[str, Any]] = []

    def done(result):
        results.append(result)
        if progress:
            progress(len(results), len(plan))

    if executor == "ray":
        _run_on_ray(plan, address, done)
    elif workers <= 1:
        for trial in plan:
            done(run_trial(trial))
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for fut in as_completed([pool.submit(run_trial, t) for t in plan]):
                done(fut.result())
    order = {t.out.as_posix(): i for i, t in enumerate(plan)}
    return sorted(results, key=lambda r: order[Path(r["out"]).as_posix()])


def _run_on_ray(plan: list[Trial], address: str | None, done: Callable[[dict], None]) -> None:
    """One Ray task per trial (one CPU each); ``address`` joins a running cluster, None starts a local one."""
    try:
        import ray
    except ImportError:
        raise ConfigError("--executor ray needs Ray: pip install 'sigframe[ray]'") from None
    started = not ray.is_initialized()
    if started:
        # workers import sigframe from their own environment: a cluster needs it installed on every node
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_trial)
        pending = [remote.remote(dataclasses.replace(t, config=t.config.resolve(), out=t.out.resolve())) for t in plan]
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            result = ray.get(ready[0])
            done(result)
    finally:
        if started:
            ray.shutdown()


# ---------------------------------------------------------------- report


def _mean_std(values: list[float]) -> str:
    if not values:
        return "-"
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.2f} +/- {sd:.2f}"


def last_sign_time(metrics: dict[str, Any]) -> float | None:
    times = metrics.get("first_recognition_s") or {}
    return max(times.values()) if times else None


def write_report(
    results: list[dict[str, Any]], out: Path, title: str = "Exploration sweep", planned: int | None = None
) -> None:
    """results.json, table.md, progress.png and trajectories.png of a sweep; ``planned``: how many trials the
    sweep has in all, when ``results`` holds only the measured ones."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps({"trials": results}, ensure_ascii=False, indent=1), encoding="utf-8")
    methods = list(dict.fromkeys(r["method"] for r in results))
    columns = list(dict.fromkeys((r["venue"], r["start"]) for r in results))

    def cell_trials(method, venue, start):
        return [
            r
            for r in results
            if r["method"] == method and r["venue"] == venue and r["start"] == start and "metrics" in r
        ]

    head = (
        "| method | "
        + " | ".join(f"{v} start {k}: coverage | {v} start {k}: time per sign (s)" for v, k in columns)
        + " |"
    )
    lines = [
        f"{title}: signage coverage and exploration time per sign (simulated)",
        "",
        head,
        "|---|" + "---|---|" * len(columns),
    ]
    for m in methods:
        cells = []
        for v, k in columns:
            ok = [r["metrics"] for r in cell_trials(m, v, k)]
            total = ok[0]["signs_total"] if ok else "?"
            cells += [
                f"{_mean_std([x['signs_recognized'] for x in ok])} / {total}",
                _mean_std([x["time_per_sign_s"] for x in ok if x["time_per_sign_s"] is not None]),
            ]
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Time to the last sign of the trials that recognised every sign, as a ratio to the oracle tour "
        "(known map, one viewpoint per sign, the robot's top speed); in brackets: such trials / trials",
        "",
        "| method | " + " | ".join(f"{v} start {k}" for v, k in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    oracle_row = []
    for v, k in columns:
        oracles = [r["oracle"]["time_s"] for r in results if r["venue"] == v and r["start"] == k and r.get("oracle")]
        oracle_row.append(f"{oracles[0]:.1f} s" if oracles else "-")
    lines.append("| oracle tour | " + " | ".join(oracle_row) + " |")
    for m in methods:
        cells = []
        for v, k in columns:
            trials = cell_trials(m, v, k)
            complete = [r for r in trials if r["metrics"]["signs_recognized"] == r["metrics"]["signs_total"]]
            ratios = [
                last_sign_time(r["metrics"]) / r["oracle"]["time_s"]
                for r in complete
                if r.get("oracle") and r["oracle"]["time_s"] > 0
            ]
            cells.append(f"{_mean_std(ratios)} [{len(complete)}/{len(trials)}]")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "False recognitions per episode: distinct wrong names, then the wrong recognitions split by whose sign "
        "they were (a shop off the map / another landmark); mean +/- std over trials, n = trials in the cell",
        "",
        "| method | " + " | ".join(f"{v} start {k}" for v, k in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    for m in methods:
        cells = []
        for v, k in columns:
            ok = [r["metrics"] for r in cell_trials(m, v, k)]
            cells.append(
                f"{_mean_std([x['false_recognitions'] for x in ok])} "
                f"({_mean_std([x.get('false_off_map', 0) for x in ok])} / "
                f"{_mean_std([x.get('false_confusions', 0) for x in ok])}), n={len(ok)}"
                if ok
                else "-"
            )
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    lines += ["", *_ratio_table(results, methods, columns, cell_trials)]
    lines += ["", *_summary_table(methods, columns, cell_trials)]
    if planned is not None and planned > len(results):
        lines += ["", f"Measured: {len(results)} of the {planned} planned trials; the other cells are not measured."]
    failed = [r for r in results if r["status"] == "error"]
    if failed:
        lines += ["", f"{len(failed)} trial(s) failed:"] + [
            f"- {r['method']} {r['venue']} start {r['start']} seed {r['seed']}: {r['error']} (see {r['out']}/error.txt)"
            for r in failed
        ]
    (out / "table.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    (out / "cells.md").write_text(_cells_table(methods, columns, cell_trials, title), encoding="utf-8")
    _progress_figure(results, methods, columns, out / "progress.png")
    _trajectory_figure(results, methods, columns, out / "trajectories.png")


SUMMARY_BASELINE = "rrt-exploration"


def _summary_table(methods, columns, cell_trials) -> list[str]:
    """One row per method over every cell it was measured in: the planner issue's suite-wide figures."""
    lines = [
        "Over the whole suite: landmark coverage and false recognitions per episode (mean +/- std over trials), "
        f"time per sign as a ratio to {SUMMARY_BASELINE}'s in the same cell (mean +/- std over the cells both "
        "were measured in), time to the last sign over the oracle tour (trials that found every landmark), "
        "and the share of planned goals that were sign viewpoints",
        "",
        f"| method | trials | landmarks found | false recognitions | time per sign / {SUMMARY_BASELINE} (cells) "
        "| last sign / oracle (trials) | viewpoint goals |",
        "|---|---|---|---|---|---|---|",
    ]

    for m in methods:
        trials = [r for cell in columns for r in cell_trials(m, *cell)]
        if not trials:
            continue
        metrics = [r["metrics"] for r in trials]
        ratios = []
        for cell in columns:
            ours, base = (
                _cell_time_per_sign(cell_trials(m, *cell)),
                _cell_time_per_sign(cell_trials(SUMMARY_BASELINE, *cell)),
            )
            if ours is not None and base:
                ratios.append(ours / base)
        complete = [
            last_sign_time(r["metrics"]) / r["oracle"]["time_s"]
            for r in trials
            if r["metrics"]["signs_recognized"] == r["metrics"]["signs_total"]
            and r.get("oracle")
            and r["oracle"]["time_s"] > 0
        ]
        kinds = Counter(goal[1] for r in trials for goal in _goals_of(r))
        share = f"{100 * kinds['viewpoint'] / sum(kinds.values()):.1f}%" if kinds else "-"
        lines.append(
            f"| {m} | {len(trials)} "
            f"| {_mean_std([100 * x['signs_recognized'] / x['signs_total'] for x in metrics if x['signs_total']])}% "
            f"| {_mean_std([x['false_recognitions'] for x in metrics])} "
            f"| {_mean_std(ratios)} ({len(ratios)}) | {_mean_std(complete)} ({len(complete)}) | {share} |"
        )
    return lines


def _cell_time_per_sign(trials: list[dict[str, Any]]) -> float | None:
    """Mean time per sign over a cell's trials that recognised any sign."""
    times = [r["metrics"]["time_per_sign_s"] for r in trials if r["metrics"]["time_per_sign_s"] is not None]
    return statistics.mean(times) if times else None


def _ratio_table(results, methods, columns, cell_trials) -> list[str]:
    """Time per sign over the baseline's, cell by cell, under the least ratio any method can reach there.

    A method that recognises all n landmarks of a cell stops no sooner than the oracle tour, so its time per
    sign is at least tour / n: over the baseline's time per sign that is the *floor* of the cell's ratio.
    Where the floor is above a target ratio, no explorer that finds every landmark meets the target in that
    cell; it says how much of a missed target is the baseline's luck rather than the method's slowness."""
    if not any(cell_trials(SUMMARY_BASELINE, *cell) for cell in columns):
        return []
    lines = [
        f"Time per sign as a ratio to {SUMMARY_BASELINE}'s in the same cell (mean over each one's trials); "
        "floor: the oracle tour's time over the landmarks, over the same baseline figure, the least ratio a "
        "method that finds every landmark can reach",
        "",
        "| method | " + " | ".join(f"{v} start {k}" for v, k in columns) + " |",
        "|---|" + "---|" * len(columns),
    ]
    base = {cell: _cell_time_per_sign(cell_trials(SUMMARY_BASELINE, *cell)) for cell in columns}
    floor = []
    for v, k in columns:
        tours = [r for r in results if r["venue"] == v and r["start"] == k and r.get("oracle") and "metrics" in r]
        ok = tours and base[(v, k)] and tours[0]["metrics"]["signs_total"]
        floor.append(
            f"{tours[0]['oracle']['time_s'] / tours[0]['metrics']['signs_total'] / base[(v, k)]:.2f}" if ok else "-"
        )
    lines.append("| floor | " + " | ".join(floor) + " |")
    for m in methods:
        if m == SUMMARY_BASELINE:
            continue
        cells = []
        for cell in columns:
            ours = _cell_time_per_sign(cell_trials(m, *cell))
            cells.append(f"{ours / base[cell]:.2f}" if ours is not None and base[cell] else "-")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return lines


def _goals_of(result: dict[str, Any]) -> list:
    """The goals an episode planned (t, kind, x, y[, viewpoint id]), from its trajectory.json; none if it has no
    file."""
    data = _read_json(Path(result["out"]) / "trajectory.json")
    return data.get("goals", []) if isinstance(data, dict) else []


def _cells_table(methods, columns, cell_trials, title: str) -> str:
    """One row per venue, start point and method: what table.md says, plus how the episodes ended."""
    lines = [
        f"{title}, one row per cell (simulated); mean +/- std over its n trials",
        "",
        "| venue | start | method | n | landmarks found | false recognitions (wrong recognitions in all n: "
        "off-map / confusions) "
        "| time per sign (s) | floor explored | stops |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for v, k in columns:
        for m in methods:
            ok = [r["metrics"] for r in cell_trials(m, v, k)]
            if not ok:
                continue
            stops = Counter(
                f"{x['stop_reason']}" + (f" at {x['sim_time_s']:.0f} s" if x["stop_reason"] != "time_limit" else "")
                for x in ok
            )
            explored = [x["explored_fraction"] for x in ok if x.get("explored_fraction") is not None]
            lines.append(
                f"| {v} | {k} | {m} | {len(ok)} | {_mean_std([x['signs_recognized'] for x in ok])} / "
                f"{ok[0]['signs_total']} | {_mean_std([x['false_recognitions'] for x in ok])} "
                f"({sum(x.get('false_off_map', 0) for x in ok)} / {sum(x.get('false_confusions', 0) for x in ok)}) "
                f"| {_mean_std([x['time_per_sign_s'] for x in ok if x['time_per_sign_s'] is not None])} "
                f"| {_mean_std([100 * e for e in explored])}% | "
                + ", ".join(f"{n}x {reason}" if n > 1 else reason for reason, n in stops.items())
                + " |"
            )
    return "\n".join(lines) + "\n"


def _progress_figure(results, methods, columns, path: Path) -> None:
    """Fig. 7: signs covered against simulated time, mean over trials, one panel per venue and start."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ncols = min(4, len(columns))  # a grid of panels: a wide suite stays readable
    nrows = math.ceil(len(columns) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.6 * ncols, 3.8 * nrows), dpi=110, squeeze=False)
    for ax in axes.flat[len(columns) :]:
        ax.set_visible(False)
    for ax, (venue, start) in zip(axes.flat, columns):
        here = [r for r in results if r["venue"] == venue and r["start"] == start and "metrics" in r]
        horizon = max((r["metrics"]["sim_time_s"] for r in here), default=1.0)
        grid = [horizon * i / 300 for i in range(301)]
        for k, m in enumerate(methods):
            curves = [sorted(r["metrics"].get("first_recognition_s", {}).values()) for r in here if r["method"] == m]
            if curves:
                mean = [statistics.mean(sum(1 for t in times if t <= g) for times in curves) for g in grid]
                # a method keeps its colour in every panel, whichever methods a panel holds
                ax.step(grid, mean, where="post", color=f"C{k % 10}", label=f"{m} ({len(curves)} trials)")
        oracle = next((r["oracle"] for r in here if r.get("oracle")), None)
        if oracle:
            ax.axvline(oracle["time_s"], color="0.4", ls="--", lw=1, label="oracle tour (all signs)")
        total = next((r["metrics"]["signs_total"] for r in here), None)
        if total:
            ax.set_ylim(0, total + 0.5)
        ax.set_title(f"{venue}, start {start}", fontsize=10)
        ax.set_xlabel("simulated time (s)")
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=6, loc="upper left")
    for row in axes:
        row[0].set_ylabel("signs covered (mean over trials)")
    fig.suptitle("Exploration progress (simulated)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _trajectory_figure(results, methods, columns, path: Path) -> None:
    """Fig. 6: the first trial's trajectory picture of each method (columns) per venue and start (rows)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt

    images: dict[tuple, Any] = {}
    for venue, start in columns:
        for m in methods:
            first = next(
                (
                    r
                    for r in results
                    if r["method"] == m
                    and r["venue"] == venue
                    and r["start"] == start
                    and "metrics" in r
                    and (Path(r["out"]) / "trajectory.png").exists()
                ),
                None,
            )
            if first is not None:
                images[(venue, start, m)] = (first["seed"], mpimg.imread(Path(first["out"]) / "trajectory.png"))
    panel_w = 6.5
    heights = []  # each row as tall as its pictures' aspect asks, plus a title line
    for venue, start in columns:
        shapes = [img.shape for (v, k, _), (_, img) in images.items() if (v, k) == (venue, start)]
        heights.append(panel_w * (shapes[0][0] / shapes[0][1] if shapes else 0.5) + 0.4)
    fig, axes = plt.subplots(
        len(columns),
        len(methods),
        figsize=(panel_w * len(methods), sum(heights)),
        dpi=100,
        squeeze=False,
        gridspec_kw={"height_ratios": heights},
    )
    for i, (venue, start) in enumerate(columns):
        for j, m in enumerate(methods):
            ax = axes[i][j]
            ax.axis("off")
            if (venue, start, m) not in images:
                ax.text(0.5, 0.5, "no finished trial", ha="center", va="center")
                continue
            seed, img = images[(venue, start, m)]
            ax.imshow(img)
            ax.set_title(f"{m} | {venue}, start {start}, seed {seed}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
