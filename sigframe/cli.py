"""The ``sigframe`` command line.

User errors (bad files, configs, plugin names) print one line per problem on
stderr, prefixed ``sigframe: error:``, and exit with status 2; no traceback.
"""

from __future__ import annotations

import json
import logging
import signal
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from . import __version__
from .config import ComponentSpec, apply_overrides, load_config, resolve_config
from .errors import SigframeError
from .registry import Kind, default_registry
from .truth import require_truth

log = logging.getLogger("sigframe")


class _Group(click.Group):
    """Turns SigframeError into a clean one-line message and exit status."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except SigframeError as err:
            for line in str(err).splitlines() or [type(err).__name__]:
                click.echo(f"sigframe: error: {line}", err=True)
            ctx.exit(err.exit_code)


@click.group(cls=_Group)
@click.version_option(__version__, prog_name="sigframe")
@click.option("-v", "--verbose", count=True, help="-v: info logs, -vv: debug logs")
def main(verbose: int) -> None:
    """Signage-aware exploration with venue maps (Chen et al., RA-L 2025)."""
    level = logging.WARNING - 10 * min(verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")


# ---------------------------------------------------------------- plugins


@main.command("plugins")
@click.option("--kind", type=click.Choice([k.value for k in Kind]), help="only this kind")
@click.option("--json", "as_json", is_flag=True, help="machine-readable output")
def plugins_cmd(kind: str | None, as_json: bool) -> None:
    """List every registered component by kind, with its params and defaults."""
    from .config import ControlSection, RunSection
    from .registry import schema_rows

    registry = default_registry()
    infos = [i for i in registry if kind is None or i.kind.value == kind]
    sections = {"run": schema_rows(RunSection), "control": schema_rows(ControlSection)} if kind is None else {}
    if as_json:
        doc = {
            "components": [i.as_dict() for i in infos],
            "sections": sections,
            "load_failures": [{"plugin": f.plugin, "error": f.error} for f in registry.load_failures],
        }
        click.echo(json.dumps(doc, ensure_ascii=False, indent=2))
        return
    console = Console(highlight=False)
    for k in Kind:
        rows = [i for i in infos if i.kind is k]
        if not rows:
            continue
        table = Table(title=f"{k.value}", title_justify="left", show_lines=True)
        table.add_column("name", style="bold")
        table.add_column("implements")
        table.add_column("params (default)")
        table.add_column("plugin", style="dim")
        for info in rows:
            params = "\n".join(
                f"{p['name']}: {p['type']} = {'<required>' if p['required'] else json.dumps(p['default'], ensure_ascii=False)}"
                + (f"  [{p['bounds']}]" if p["bounds"] else "")
                for p in info.params_schema()
            )
            table.add_row(info.name, info.summary, params or "-", info.plugin)
        console.print(table)
    for section, rows in sections.items():
        table = Table(title=f"{section} (config section)", title_justify="left", show_lines=True)
        for column in ("setting", "default", "bounds", "meaning"):
            table.add_column(column)
        for p in rows:
            table.add_row(p["name"], json.dumps(p["default"], ensure_ascii=False), p["bounds"] or "-", p["description"])
        console.print(table)
    if not infos:
        console.print(f"no {kind or ''} components registered".replace("  ", " "))
    for failure in registry.load_failures:
        console.print(f"[red]plugin {failure.plugin} failed to load:[/red] {failure.error}")


# ---------------------------------------------------------------- methods


@main.command("methods")
@click.option("--json", "as_json", is_flag=True, help="machine-readable output")
def methods_cmd(as_json: bool) -> None:
    """The paper's compared methods as named presets for `bench explore --method NAME`."""
    from .harness.methods import PRESETS, presets

    found = presets()
    if as_json:
        click.echo(
            json.dumps(
                [
                    {"name": m.label, "description": m.description, "paper": m.paper, "set": list(m.overrides)}
                    for m in found
                ],
                ensure_ascii=False,
                indent=2,
            )
        )
        return
    table = Table(title=f"methods ({PRESETS})", title_justify="left", show_lines=True)
    for column in ("name", "what it is", "paper", "--set"):
        table.add_column(column)
    for m in found:
        table.add_row(m.label, m.description, m.paper, "\n".join(m.overrides) or "-")
    Console(highlight=False).print(table)


# ---------------------------------------------------------------- validate


method_option = click.option(
    "--method",
    "method",
    default=None,
    metavar="NAME|FILE.yaml",
    help="a compared method (`sigframe methods`) whose overrides apply before --set's",
)


def load_method_config(config: Path, method: str | None, overrides: tuple[str, ...]):
    """CONFIG turned into the compared method ``method`` (None: as it is), then ``overrides``."""
    from .harness.methods import Method

    preset = () if method is None else Method.parse(method).overrides
    return load_config(config, [*preset, *overrides])


@main.command("validate")
@click.argument("config", type=click.Path(path_type=Path))
@method_option
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="dotted override")
@click.option("--print", "show", is_flag=True, help="print the resolved config")
def validate_cmd(config: Path, method: str | None, overrides: tuple[str, ...], show: bool) -> None:
    """Check CONFIG against the registered plugins; non-zero exit with the reasons if bad."""
    cfg = load_method_config(config, method, overrides)
    if show:
        click.echo(cfg.to_yaml(), nl=False)
    stages = ", ".join(f"{k.value}={c.info.name}" for k, c in cfg.components.items())
    click.echo(f"{config}: ok ({stages or 'no stages'}; seed={cfg.run.seed})", err=show)


# ---------------------------------------------------------------- venue


@main.group("venue")
def venue_grp() -> None:
    """Venue maps: read names and positions, build the topological graph and route."""


_SUFFIX_READER = {".json": "json", ".geojson": "osm-indoor"}


@venue_grp.command("parse")
@click.argument("source", type=click.Path(path_type=Path))
@click.option(
    "--out",
    "out",
    required=True,
    type=click.Path(path_type=Path),
    help="venue JSON to write; a PNG of graph and route is written beside it",
)
@click.option("--reader", default=None, help="venue reader plugin (default: by file suffix; image otherwise)")
@click.option("--level", default=None, help="OSM level (osm-indoor reader)")
@click.option("--route", "route_name", default="tsp", show_default=True, help="route plugin")
@click.option("--gamma-map", type=float, default=None, help="edge threshold (venue-map units; default Table I: 150)")
@click.option("--start", default=None, help="route start landmark (id or name)")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="reader/route params, e.g. --set venue.params.min_score=0.8",
)
def venue_parse_cmd(
    source: Path,
    out: Path,
    reader: str | None,
    level: str | None,
    route_name: str,
    gamma_map: float | None,
    start: str | None,
    seed: int,
    overrides: tuple[str, ...],
) -> None:
    """Read a venue map (image, venue JSON or OSM indoor GeoJSON) into OUT (JSON + PNG)."""
    from .venue.draw import draw_venue

    reader = reader or _SUFFIX_READER.get(source.suffix.lower(), "image")
    venue_params: dict = {"path": str(source)}
    if level is not None:
        venue_params["level"] = level
    route_params: dict = {}
    if gamma_map is not None:
        route_params["gamma_map"] = gamma_map
    data = {
        "venue": ComponentSpec(name=reader, params=venue_params).model_dump(),
        "route": ComponentSpec(name=route_name, params=route_params).model_dump(),
        "run": {"seed": seed},
    }
    data = apply_overrides(data, overrides)
    cfg = resolve_config(data, source="command line")
    venue = cfg.component(Kind.VENUE).build().read()
    route = cfg.component(Kind.ROUTE).build().plan(venue, start=start, seed=cfg.run.seed)
    out = out if out.suffix.lower() == ".json" else out / "venue.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    topology = {
        "route_plugin": route_name,
        "params": cfg.component(Kind.ROUTE).params.model_dump(mode="json"),
        "edges": [
            {"a": a, "b": b, "distance": round(d["weight"], 3), "joined": d["joined"]}
            for a, b, d in route.graph.edges(data=True)
        ],
        "route": list(route.order),
        "route_names": [route.graph.nodes[n]["name"] for n in route.order],
        "route_length": round(route.length, 3),
    }
    venue.write_json(out, extra={"topology": topology})
    png = draw_venue(venue, route, out.with_suffix(".png"))
    click.echo(f"{len(venue.landmarks)} landmarks: {', '.join(venue.names)}")
    click.echo(f"route: {' -> '.join(topology['route_names'])}")
    click.echo(f"wrote {out} and {png}")


# ---------------------------------------------------------------- run


@main.command("run")
@click.argument("config", type=click.Path(path_type=Path))
@method_option
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="dotted override")
@click.option(
    "--out", "out", type=click.Path(path_type=Path), default=None, help="output folder (default: run.out_dir)"
)
@click.option("--quiet", is_flag=True, help="no progress bar")
@click.option(
    "--rerun",
    "rerun",
    type=click.Path(path_type=Path),
    default=None,
    metavar="FILE.rrd",
    help="also record the episode for the Rerun viewer (needs sigframe[rerun])",
)
@click.option(
    "--record",
    "record",
    type=click.Path(path_type=Path),
    default=None,
    metavar="FILE.mcap",
    help="also record the sensor streams as a ROS 2 MCAP bag (ground truth, if any, in FILE.truth.json)",
)
def run_cmd(
    config: Path,
    method: str | None,
    overrides: tuple[str, ...],
    out: Path | None,
    quiet: bool,
    rerun: Path | None,
    record: Path | None,
) -> None:
    """Run one exploration episode (Algorithm 1); write metrics.json, the trajectory and the signage map."""
    from .harness.run import run_episode

    cfg = load_method_config(config, method, overrides)
    out = out or cfg.run.out_dir
    if out is None:
        raise SigframeError(f"{config}: no output folder: pass --out DIR or set run.out_dir")
    if rerun is not None and rerun.suffix != ".rrd":
        raise click.BadParameter(f"{rerun}: a Rerun recording file must end in .rrd", param_hint="--rerun")
    if record is not None and record.suffix != ".mcap":
        raise click.BadParameter(f"{record}: a ROS 2 MCAP file must end in .mcap", param_hint="--record")
    metrics = run_episode(cfg, Path(out), show_progress=not quiet, rerun=rerun, handle_signals=True, record=record)
    keys = (
        "signs_recognized",
        "signs_total",
        "false_recognitions",
        "coverage",
        "time_per_sign_s",
        "sim_time_s",
        "wall_time_s",
        "path_length_m",
        "stop_reason",
    )
    click.echo(json.dumps({k: metrics[k] for k in keys}, ensure_ascii=False))
    extra = "".join(f" and {p}" for p in (rerun, record) if p is not None)
    click.echo(f"wrote {out}/metrics.json, trajectory.png, signage_map.json" + extra)
    if "signal" in metrics:  # interrupted: outputs are written, the exit status says how it ended
        from .harness.run import SIGNAL_EXIT_STATUS

        click.get_current_context().exit(SIGNAL_EXIT_STATUS[getattr(signal, metrics["signal"])])


# ---------------------------------------------------------------- sim


@main.group("sim")
def sim_grp() -> None:
    """The environment of a config: example frames and a top-down picture."""


def _environment(config: Path, overrides: tuple[str, ...]):
    cfg = load_config(config, overrides)
    return cfg, cfg.component(Kind.ENVIRONMENT).build()


@sim_grp.command("render")
@click.argument("config", type=click.Path(path_type=Path))
@click.option("--out", "out", required=True, type=click.Path(path_type=Path), help="folder for the frames")
@click.option("--frames", default=4, show_default=True, help="frames: the start pose, then views of shop signs")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE")
def sim_render_cmd(config: Path, out: Path, frames: int, overrides: tuple[str, ...]) -> None:
    """Save example RGB, depth and LiDAR frames of CONFIG's environment to OUT."""
    from PIL import Image

    from .harness.viz import depth_image, draw_lidar

    cfg, env = _environment(config, overrides)
    out.mkdir(parents=True, exist_ok=True)
    try:
        observations = [("start", env.reset(cfg.run.seed))]
        # further frames from 4-6 m in front of shop signs (a tool's use of ground truth)
        for sign in require_truth(env, "sim render").truth().landmark_signs[: max(0, frames - 1)]:
            for dist in (5.0, 4.0, 6.0, 3.0):
                try:
                    observations.append((sign.id.replace("/", "_"), env.set_pose(sign.viewing_pose(dist))))
                    break
                except SigframeError:
                    continue
        for k, (tag, obs) in enumerate(observations):
            stem = out / f"frame{k:02d}_{tag}"
            if obs.rgb is not None:
                Image.fromarray(obs.rgb).save(f"{stem}_rgb.png")
            if obs.depth is not None:
                Image.fromarray(depth_image(obs.depth)).save(f"{stem}_depth.png")
            draw_lidar(obs, f"{stem}_lidar.png")
    finally:
        env.close()
    click.echo(f"wrote {len(observations)} frames (rgb, depth, lidar) to {out}")


@sim_grp.command("show")
@click.argument("config", type=click.Path(path_type=Path))
@click.option(
    "--out",
    "out",
    type=click.Path(path_type=Path),
    default=None,
    help="PNG to write (default: world.png beside the config's run.out_dir or ./)",
)
@click.option(
    "--venue-map",
    "venue_png",
    type=click.Path(path_type=Path),
    default=None,
    help="also draw the venue map the robot is given (generated maps)",
)
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE")
def sim_show_cmd(config: Path, out: Path | None, venue_png: Path | None, overrides: tuple[str, ...]) -> None:
    """Top-down picture of CONFIG's world: shops, names, signs, start pose."""
    from .harness.viz import draw_world, world_summary

    cfg, env = _environment(config, overrides)
    out = out or (cfg.run.out_dir or Path(".")) / "world.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        start = env.reset(cfg.run.seed).pose
        truth = require_truth(env, "sim show").truth()
        draw_world(truth, out, start=start, landmarks=set(env.venue_map().names))
        summary = world_summary(truth, env.venue_map())
        out.with_suffix(".json").write_text(json.dumps(summary, ensure_ascii=False, indent=2), encoding="utf-8")
        if venue_png is not None:
            writer = getattr(env, "write_venue_map", None)
            if writer is None:
                raise SigframeError(
                    f"environment {cfg.component(Kind.ENVIRONMENT).info.name!r} cannot draw its venue map"
                )
            venue_png.parent.mkdir(parents=True, exist_ok=True)
            writer(venue_png).write_json(venue_png.with_suffix(".json"))
    finally:
        env.close()
    extra = f" and {venue_png} (+ .json)" if venue_png else ""
    click.echo(json.dumps({k: summary[k] for k in ("shops", "landmarks", "signs", "walkable_m2")}))
    click.echo(f"wrote {out}, {out.with_suffix('.json')}{extra}")


# ---------------------------------------------------------------- bench


@main.group("bench")
def bench_grp() -> None:
    """Benchmarks in the paper's layout (Table II)."""


@bench_grp.command("recall")
@click.option(
    "--dataset",
    type=click.Path(path_type=Path),
    default=None,
    help="dataset folder (labels.csv); default: render the paper's protocol in the simulated mall",
)
@click.option(
    "--config",
    "configs",
    multiple=True,
    type=click.Path(path_type=Path),
    help="method configs (spotter, generator, recognizer); default: Table II's methods",
)
@click.option("--out", "out", required=True, type=click.Path(path_type=Path))
@click.option("--shops", default=18, show_default=True, help="protocol: shops on the map in the simulated mall")
@click.option(
    "--offmap-shops",
    default=None,
    type=click.IntRange(min=0),
    help="protocol: shops off the map beside them (default: as many as --shops; 0: the closed set)",
)
@click.option("--views", default=5, show_default=True, help="protocol: views per shop")
@click.option("--seed", default=0, show_default=True)
def bench_recall_cmd(
    dataset: Path | None,
    configs: tuple[Path, ...],
    out: Path,
    shops: int,
    offmap_shops: int | None,
    views: int,
    seed: int,
) -> None:
    """Recall@1/@2 over shops on the map, false accepts of shops off it, prior-building time and frames/s of each
    recognizer (Table II, open set)."""
    from .harness.recall import method_configs, read_dataset, render_protocol_dataset, run_recall, write_report

    off = shops if offmap_shops is None else offmap_shops
    source = (
        str(dataset)
        if dataset
        else f"simulated: procedural mall, {shops} shops on the map + {off} off it x {views} views, seed {seed}"
    )
    if dataset is None:
        dataset = render_protocol_dataset(
            out / "dataset", shops=shops, views_per_shop=views, seed=seed, offmap_shops=off
        )
    items, names = read_dataset(dataset)
    methods = method_configs(list(configs) or None)
    results = run_recall(items, names, methods)
    on = sum(v.on_map for v in items)
    info = {"source": source, "views": on, "offmap_views": len(items) - on, "names": len(names), "path": str(dataset)}
    write_report(results, info, out)
    click.echo((out / "table.md").read_text(encoding="utf-8"), nl=False)


@bench_grp.command("explore")
@click.argument("configs", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("--out", "out", required=True, type=click.Path(path_type=Path))
@click.option(
    "--method",
    "methods",
    multiple=True,
    metavar="NAME|FILE.yaml|'LABEL: KEY=VALUE ...'",
    help="a compared method: a preset (`sigframe methods`), a preset file, or a label and the overrides "
    "that make it (repeat; default: the configs as they are)",
)
@click.option("--starts", default=2, show_default=True, help="start points per venue (see --start-param)")
@click.option(
    "--start-param",
    default="environment.params.robot.start_choice",
    show_default=True,
    help="the config key that picks a start point ('' for an environment without start points)",
)
@click.option("--trials", default=3, show_default=True, help="seeded trials per start point")
@click.option("--workers", default=1, show_default=True, help="local worker processes")
@click.option("--executor", type=click.Choice(["local", "ray"]), default="local", show_default=True)
@click.option("--address", default=None, help="Ray cluster address (default: start a local Ray instance)")
@click.option("--title", default="Exploration sweep", show_default=True, help="heading of table.md")
@click.option(
    "--report",
    "report",
    type=click.Path(path_type=Path),
    default=None,
    help="folder for table.md, results.json and the figures (default: OUT); sweeps sharing OUT share trials",
)
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="applied to every trial")
@click.option(
    "--measured-only",
    is_flag=True,
    help="run no trial: report the finished ones under OUT and say how many of the planned trials they are",
)
def bench_explore_cmd(
    configs: tuple[Path, ...],
    out: Path,
    methods: tuple[str, ...],
    starts: int,
    start_param: str,
    trials: int,
    workers: int,
    executor: str,
    address: str | None,
    title: str,
    report: Path | None,
    overrides: tuple[str, ...],
    measured_only: bool,
) -> None:
    """Tables III-IV: METHODS x venue CONFIGS x start points x trials, with the oracle tour.

    Resumes finished trials; a crashing trial is reported and the sweep goes on.
    """
    from .harness.explore import measured_trials, plan_trials, run_sweep, write_report
    from .harness.methods import Method

    parsed = [Method.parse(m) for m in methods] or [Method("as-configured")]
    for cfg in configs:  # fail early on a bad config or override, not in a worker
        for m in parsed:
            load_config(cfg, [*overrides, *m.overrides])
    plan = plan_trials(list(configs), parsed, starts, trials, out, overrides, start_param or None)
    if measured_only:
        results = measured_trials(plan)
        if not results:
            raise click.UsageError(f"no finished trial of this sweep under {out}")
    else:
        results = run_sweep(
            plan,
            workers,
            executor,
            address,
            progress=lambda done, total: click.echo(f"trial {done}/{total} done", err=True),
        )
    report = report or out
    write_report(results, report, title, planned=len(plan))
    click.echo((report / "table.md").read_text(encoding="utf-8"), nl=False)


@bench_grp.command("misses")
@click.argument("trials", type=click.Path(path_type=Path, exists=True, file_okay=False))
@click.option("--out", "out", required=True, type=click.Path(path_type=Path))
def bench_misses(trials: Path, out: Path) -> None:
    """Why the finished trials under TRIALS (a sweep's OUT/trials) missed the landmarks they missed.

    Each miss is judged from the robot's true trajectory against the world's
    truth: never in the camera's view, seen only far or askew, or seen well
    (a recognition miss). Writes misses.json and misses.md.
    """
    from .harness.misses import misses_report

    misses_report(trials, out)
    click.echo((out / "misses.md").read_text(encoding="utf-8"), nl=False)
