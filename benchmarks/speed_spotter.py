"""The text detector in fp32 and int8 (and with the zoomed second pass): speed, and recognition of simulated signs
seen from afar and askew.

    python benchmarks/speed_spotter.py [--config examples/explore-scene2.yaml] [--method PRESET] [--repeats 15]
        [--zoom 3] [--arcs 3] [--parallel 2]

Every landmark sign of the config's simulated venue is viewed from 4, 8, 12
and 16 m, head-on and 40 degrees to either side (views whose pose is blocked,
or where the sign covers under 50 pixels, are skipped). For each detector
precision: in how many views the right name is recognised (the config's
recognizer over every venue name, score >= its gamma_recall) and the median
detector and spotter (detector + recognition) times. Medians on this machine:
compare within one run. ``--arcs`` adds fp32 with the zoomed pass, without and with
arched text read along its arc (the open-world presets' spotter). ``--method`` applies
a preset's overrides first (its recognizer, say); each variant sets the spotter's
precision, zoom and arcs itself. ``--parallel N`` instead times the spotter in N
processes at once on one view (as N episodes of a sweep share the cores), with
onnxruntime's threads spin-waiting or not, at 1 and 2 threads.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def sign_views(env, distances=(4.0, 8.0, 12.0, 16.0), angles=(-40.0, 0.0, 40.0)):
    """(label, rgb) for every view of a landmark sign that is free and shows it."""
    from sigframe.errors import InputError

    env.reset(0)
    views = []
    for sign in env.truth().landmark_signs:
        for d in distances:
            for a in angles:
                try:
                    obs = env.set_pose(sign.viewing_pose(d, a))
                except InputError:  # inside a wall or a shop
                    continue
                if obs.rgb is not None and sign.id in env.visible_signs(50):
                    views.append((sign.text, obs.rgb.copy()))
    return views


def _spot_ms(cls, params: dict, rgb, repeats: int, start) -> float:
    """Median ms of the spotter ``cls(params)`` on ``rgb``, timed once every process of the run has warmed up."""
    spotter = cls(cls.Params.model_validate(params))
    spotter.spot(rgb)
    start.wait()
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        spotter.spot(rgb)
        times.append(1000 * (time.perf_counter() - t0))
    return statistics.median(times)


def parallel(cls, spotter_params: dict, rgb, processes: int, repeats: int) -> dict:
    """ms a frame in each of ``processes`` spotters running at once, per thread count and spinning."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    out = {}
    with ctx.Manager() as manager:
        for threads in (2, 1):
            for spinning in (True, False):
                start = manager.Barrier(processes)
                params = {**spotter_params, "threads": threads, "thread_spinning": spinning}
                with ctx.Pool(processes) as pool:
                    ms = pool.starmap(_spot_ms, [(cls, params, rgb, repeats, start)] * processes)
                key = f"threads={threads} spinning={'on' if spinning else 'off'}"
                out[key] = {"spot_ms_median_per_process": [round(m, 1) for m in ms]}
                print(key, json.dumps(out[key]), flush=True)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(REPO / "examples" / "explore-scene2.yaml"))
    ap.add_argument("--method", default=None, help="a method preset whose overrides apply first (sigframe methods)")
    ap.add_argument("--repeats", type=int, default=15, help="detector runs timed per precision")
    ap.add_argument("--zoom", type=int, default=3, help="also int8 with this many zoomed second-pass areas (0: not)")
    ap.add_argument("--only", default=None, help="run only these variants (comma-separated names, as printed)")
    ap.add_argument("--arcs", type=int, default=3, help="also fp32+zoom with this many arc tries a frame (0: not)")
    ap.add_argument(
        "--parallel", type=int, default=0, help="time this many spotters at once instead (threads, spinning)"
    )
    args = ap.parse_args()

    from sigframe.config import load_config
    from sigframe.harness.methods import Method
    from sigframe.registry import Kind
    from sigframe.signage import TextEvidence

    overrides = Method.parse(args.method).overrides if args.method else ()
    cfg = load_config(args.config, [*overrides, "environment.params.world.pedestrians=0"])
    c = cfg.components
    env = c[Kind.ENVIRONMENT].build()
    try:
        venue = env.venue_map()
        views = sign_views(env)
    finally:
        env.close()
    generator = c[Kind.GENERATOR].build() if Kind.GENERATOR in c else None
    out = {"config": args.config, "views": len(views)}
    spotter_spec = c[Kind.SPOTTER]
    if args.parallel:
        params = spotter_spec.params.model_dump(exclude={"threads", "thread_spinning"})
        out["parallel"] = parallel(spotter_spec.info.cls, params, views[0][1], args.parallel, args.repeats)
        print(json.dumps(out, indent=1, ensure_ascii=False))
        return
    plain = {"zoom_regions": 0, "arc_regions": 0, "det_score_mode": "fast"}
    variants = {"fp32": {**plain, "det_precision": "fp32"}, "int8": {**plain, "det_precision": "int8"}}
    if args.zoom:
        variants[f"int8+zoom{args.zoom}"] = {**plain, "det_precision": "int8", "zoom_regions": args.zoom}
    if args.arcs:
        zoom = {**plain, "det_precision": "fp32", "zoom_regions": args.zoom}
        variants[f"fp32+zoom{args.zoom}"] = zoom
        variants[f"fp32+zoom{args.zoom}+arcs{args.arcs}"] = {**zoom, "arc_regions": args.arcs, "det_score_mode": "slow"}
    if args.only:
        wanted = set(args.only.split(","))
        if wanted - set(variants):
            ap.error(f"--only: no variant {', '.join(sorted(wanted - set(variants)))}; there are {', '.join(variants)}")
        variants = {k: v for k, v in variants.items() if k in wanted}
    for precision, update in variants.items():
        spotter = spotter_spec.info.cls(spotter_spec.params.model_copy(update=update))
        recognizer = c[Kind.RECOGNIZER].build()
        recognizer.prepare(venue.names, spotter, generator)
        gamma = recognizer.params.gamma_recall
        right = wrong = 0
        spot_ms = []
        for label, rgb in views:
            t0 = time.perf_counter()
            regions = spotter.spot(rgb)
            spot_ms.append(1000 * (time.perf_counter() - t0))
            names = set()
            for region in regions:
                match = recognizer.recognise(TextEvidence.of(region))
                if match is not None:
                    names.add(match.name)
            right += label in names
            wrong += len(names - {label})
        det_ms = []
        rgb = views[0][1]
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            spotter.detect(rgb)
            det_ms.append(1000 * (time.perf_counter() - t0))
        out[precision] = {
            "views_with_the_name_recognised": f"{right}/{len(views)} (gamma_recall {gamma})",
            "other_names_recognised": wrong,  # neighbouring signs in view, or errors
            "detector_ms_median": round(statistics.median(det_ms), 1),
            "spotter_ms_median": round(statistics.median(spot_ms), 1),
        }
        print(precision, json.dumps(out[precision]), flush=True)
    if "fp32" in out and "int8" in out:
        out["detector_speedup"] = round(out["fp32"]["detector_ms_median"] / out["int8"]["detector_ms_median"], 2)
    print(json.dumps(out, indent=1, ensure_ascii=False))


if __name__ == "__main__":
    main()
