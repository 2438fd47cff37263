"""The command line as a user meets it: exit codes, one-line errors, no tracebacks."""

from __future__ import annotations

import json

import pytest
from conftest import REPO, run_sigframe


def test_plugins_lists_components_by_kind(cli):
    res = cli("plugins", "--json")
    assert res.exit_code == 0
    doc = json.loads(res.output)
    by_kind = {}
    for c in doc["components"]:
        by_kind.setdefault(c["kind"], []).append(c["name"])
    assert by_kind == {
        "venue": ["image", "json", "osm-indoor"],
        "route": ["tsp"],
        "environment": ["replay", "sim-mall"],
        "spotter": ["ppocr"],
        "generator": ["diffusers", "folder", "font", "synth"],
        "recognizer": ["chinese-clip", "clip", "ocr-edit", "retrieval"],
        "fusion": ["ovir3d", "single-view"],
        "aligner": ["kalman", "magsac", "ransac"],
        "planner": ["nearest-frontier", "rrt-exploration", "signage-aware"],
        "path_planner": ["astar", "ompl-informed-rrtstar"],
        "frontier_detector": ["grid", "rrt"],
        "mapper": ["occupancy"],
    }
    sim = next(c for c in doc["components"] if c["name"] == "sim-mall")
    params = {p["name"]: p["default"] for p in sim["params"]}
    assert params["camera.hfov_deg"] == 70.5 and params["robot.v_max"] == 0.8  # Table I, flattened
    tsp = next(c for c in doc["components"] if c["name"] == "tsp")
    assert {"name": "gamma_map", "type": "float", "default": 150.0}.items() <= next(
        p for p in tsp["params"] if p["name"] == "gamma_map"
    ).items()
    assert "IV-A" in tsp["summary"]
    assert doc["load_failures"] == []


def test_plugins_table_and_kind_filter(cli):
    res = cli("plugins", "--kind", "route")
    assert res.exit_code == 0 and "tsp" in res.output and "osm-indoor" not in res.output
    assert "gamma_map" in res.output


def test_validate_ok_and_print(cli, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("route: {name: tsp}\nrun: {seed: 2}\n")
    res = cli("validate", cfg, "--set", "route.params.gamma_map=99", "--print")
    assert res.exit_code == 0
    assert "gamma_map: 99.0" in res.stdout
    assert "ok (route=tsp; seed=2)" in res.stderr
    # a compared method's overrides come first, --set's after them
    res = cli("validate", cfg, "--method", "gamma: route.params.gamma_map=5", "--set", "run.seed=3", "--print")
    assert res.exit_code == 0 and "gamma_map: 5.0" in res.stdout and "seed=3" in res.stderr
    res = cli(
        "validate", cfg, "--method", "gamma: route.params.gamma_map=5", "--set", "route.params.gamma_map=7", "--print"
    )
    assert res.exit_code == 0 and "gamma_map: 7.0" in res.stdout


def test_examples_validate(cli):
    for cfg in sorted((REPO / "examples").rglob("*.yaml")):
        res = cli("validate", cfg)
        assert res.exit_code == 0, (cfg, res.output)


@pytest.mark.parametrize(
    "content, extra, needle",
    [
        ("route: {name: tsp\n", [], "malformed YAML"),
        ("route: {name: tssp}\n", [], "route.name: unknown route 'tssp'"),
        (
            "route: {name: tsp, params: {gamma_map: far}}\n",
            [],
            "route.params.gamma_map: Input should be a valid number",
        ),
        ("route: {name: tsp}\n", ["--set", "route.params.gamma_map=-1"], "--set route.params.gamma_map"),
    ],
)
def test_validate_bad_configs_exit_nonzero_with_one_line_and_no_traceback(tmp_path, content, extra, needle):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text(content)
    proc = run_sigframe("validate", cfg, *extra)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sigframe: error: ") and needle in lines[0]


def test_venue_parse_writes_json_and_picture(cli, venues, tmp_path):
    out = tmp_path / "v" / "venue.json"
    res = cli("venue", "parse", venues / "scene1.jpg", "--out", out, "--start", "Briketenia")
    assert res.exit_code == 0, res.output
    doc = json.loads(out.read_text(encoding="utf-8"))
    assert sorted(lm["name"] for lm in doc["landmarks"]) == sorted(["Briketenia", "i.teeea", "梨满園", "三木屋"])
    assert doc["topology"]["route_names"][0] == "Briketenia"
    assert len(doc["topology"]["route"]) == 4
    png = out.with_suffix(".png")
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the written JSON reads back through the json reader
    res = cli("venue", "parse", out, "--out", tmp_path / "again.json")
    assert res.exit_code == 0 and "4 landmarks" in res.output


def test_venue_parse_osm(cli, venues, tmp_path):
    res = cli(
        "venue",
        "parse",
        venues / "caserne.geojson",
        "--level",
        "0",
        "--gamma-map",
        "20",
        "--out",
        tmp_path / "caserne.json",
    )
    assert res.exit_code == 0, res.output
    assert res.output.startswith("33 landmarks")


@pytest.mark.parametrize(
    "make, args, needle",
    [
        (lambda d: (d / "e.png").write_bytes(b""), ["e.png"], "e.png: venue-map image file is empty"),
        (lambda d: (d / "x.jpg").write_text("nope"), ["x.jpg"], "x.jpg: cannot decode venue-map image"),
        (lambda d: None, ["missing.png"], "missing.png: no such venue-map image file"),
        (
            lambda d: (d / "g.geojson").write_text('{"type": "FeatureCollection", "features": []}'),
            ["g.geojson"],
            "no indoor polygons",
        ),
        (lambda d: None, ["CASERNE", "--level", "9"], "level 9 does not exist; levels: -1, 0, 1"),
        (lambda d: None, ["CASERNE", "--reader", "osm-indor"], "did you mean 'osm-indoor'?"),
        (lambda d: None, ["CASERNE", "--start", "Nowhere"], "no landmark 'Nowhere'"),
        (lambda d: None, ["CASERNE", "--set", "venue.params.min_area_m2=-1"], "venue.params.min_area_m2"),
    ],
)
def test_venue_parse_bad_input(tmp_path, venues, make, args, needle):
    make(tmp_path)
    args = [str(venues / "caserne.geojson") if a == "CASERNE" else a for a in args]
    proc = run_sigframe("venue", "parse", *args, "--out", tmp_path / "o.json", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sigframe: error: ") and needle in lines[0], lines


def test_map_with_no_names_via_cli(tmp_path):
    import cv2
    import numpy as np

    cv2.imwrite(str(tmp_path / "blank.png"), np.full((300, 400, 3), 230, np.uint8))
    proc = run_sigframe("venue", "parse", tmp_path / "blank.png", "--out", tmp_path / "o.json")
    assert proc.returncode == 2 and "no text found on the map" in proc.stderr
    assert "Traceback" not in proc.stderr
