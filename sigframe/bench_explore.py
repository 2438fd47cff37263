"""Exploration sweeps (paper V-C, Table III): configs x start points x seeded trials, one harness.

Every trial is one ``sigframe run`` in its own process, written to
``OUT/trials/<config>/start<k>/seed<s>/``. A trial whose ``metrics.json``
exists is not run again (an interrupted sweep resumes); a trial that crashes
leaves ``error.txt`` and the sweep goes on. ``results.json`` holds every trial,
``table.md`` the paper's layout (coverage "mean +/- std / N", time per sign
"mean +/- std"), ``progress.png`` the Fig. 7 curves (signs covered over time).
"""

from __future__ import annotations

import json
import logging
import statistics
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Trial:
    config: Path
    label: str
    start: int
    seed: int
    overrides: tuple[str, ...]
    out: Path


def plan_trials(configs: list[Path], starts: int, trials: int, out: Path, overrides: tuple[str, ...] = ()) -> list[Trial]:
    plan = []
    for cfg in configs:
        for k in range(starts):
            for s in range(trials):
                plan.append(Trial(cfg, cfg.stem, k, s, overrides, out / "trials" / cfg.stem / f"start{k}" / f"seed{s}"))
    return plan


def run_trial(trial: Trial) -> dict[str, Any]:
    """Run one trial (in a worker process); its metrics, or its error."""
    from .config import load_config
    from .pipeline import run_episode

    done = trial.out / "metrics.json"
    if done.exists():
        return {"status": "cached", "metrics": json.loads(done.read_text(encoding="utf-8"))}
    trial.out.mkdir(parents=True, exist_ok=True)
    try:
        cfg = load_config(trial.config, [*trial.overrides, f"run.seed={trial.seed}",
                                         f"environment.params.robot.start_choice={trial.start}"])
        return {"status": "ok", "metrics": run_episode(cfg, trial.out, show_progress=False)}
    except Exception as err:  # noqa: BLE001 - a crashing trial must not stop the sweep
        (trial.out / "error.txt").write_text(traceback.format_exc(), encoding="utf-8")
        return {"status": "error", "error": f"{type(err).__name__}: {err}"}


def run_sweep(plan: list[Trial], workers: int = 1, progress=None) -> list[dict[str, Any]]:
    results: list[dict[str, Any]] = []
    if workers <= 1:
        for trial in plan:
            results.append({**_key(trial), **run_trial(trial)})
            if progress:
                progress(len(results), len(plan))
        return results
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(run_trial, t): t for t in plan}
        for fut in as_completed(futures):
            results.append({**_key(futures[fut]), **fut.result()})
            if progress:
                progress(len(results), len(plan))
    order = {(t.label, t.start, t.seed): i for i, t in enumerate(plan)}
    return sorted(results, key=lambda r: order[(r["config"], r["start"], r["seed"])])


def _key(t: Trial) -> dict[str, Any]:
    return {"config": t.label, "start": t.start, "seed": t.seed, "out": str(t.out)}


def _mean_std(values: list[float]) -> str:
    if not values:
        return "-"
    sd = statistics.stdev(values) if len(values) > 1 else 0.0
    return f"{statistics.mean(values):.2f} +/- {sd:.2f}"


def write_report(results: list[dict[str, Any]], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps({"trials": results}, ensure_ascii=False, indent=1), encoding="utf-8")
    configs = list(dict.fromkeys(r["config"] for r in results))
    starts = sorted({r["start"] for r in results})
    lines = ["Coverage rates and exploration time per sign (simulated)", "",
             "| config | " + " | ".join(f"start {k}: coverage | start {k}: time per sign (s)" for k in starts) + " |",
             "|---|" + "---|---|" * len(starts)]
    for c in configs:
        cells = []
        for k in starts:
            ok = [r["metrics"] for r in results if r["config"] == c and r["start"] == k and "metrics" in r]
            total = ok[0]["signs_total"] if ok else "?"
            cov = _mean_std([m["signs_recognized"] for m in ok])
            tps = _mean_std([m["time_per_sign_s"] for m in ok if m["time_per_sign_s"] is not None])
            cells += [f"{cov} / {total}", tps]
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    failed = [r for r in results if r["status"] == "error"]
    if failed:
        lines += ["", f"{len(failed)} trial(s) failed:"] + [f"- {r['config']} start {r['start']} seed {r['seed']}: {r['error']}" for r in failed]
    (out / "table.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    fig, ax = plt.subplots(figsize=(7, 4), dpi=110)
    for c in configs:
        for k in starts:
            curves = []
            for r in results:
                if r["config"] != c or r["start"] != k or "metrics" not in r:
                    continue
                times = sorted(r["metrics"].get("first_recognition_s", {}).values())
                curves.append(times)
            if not curves:
                continue
            horizon = max((r["metrics"]["sim_time_s"] for r in results if r["config"] == c and "metrics" in r), default=1)
            grid = [horizon * i / 200 for i in range(201)]
            mean = [statistics.mean(sum(1 for t in times if t <= g) for times in curves) for g in grid]
            ax.step(grid, mean, where="post", label=f"{c}, start {k} ({len(curves)} trials)")
    ax.set_xlabel("simulated time (s)")
    ax.set_ylabel("signs covered (mean over trials)")
    ax.set_title("Exploration progress (simulated)", fontsize=10)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "progress.png")
    plt.close(fig)
