"""The simulated mall: worlds, sensors, ground truth, robot, venue maps, bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from conftest import REPO, VENUES
from pydantic import ValidationError
from rapidfuzz import fuzz

from sigframe import default_registry
from sigframe.errors import InputError
from sigframe.types import PathCommand, Pose2D, VelocityCommand

SimMall = default_registry().get("environment", "sim-mall").cls


def make(**world):
    params = {"world": {"source": "scene1", "layout": "landmarks-only", "pedestrians": 0, **world}}
    if world.get("source", "scene1") not in ("scene1", "scene2"):
        params["venue_map"] = {"source": "generated"}
    return SimMall(SimMall.Params(**params))


@pytest.fixture(scope="module")
def scene1():
    env = make()
    env.reset(0)
    yield env
    env.close()


def test_paper_scene_worlds_have_the_map_names():
    env = make(source="scene2")
    try:
        env.reset(0)
        assert sorted(s.name for s in env.truth().shops) == sorted(
            ["泰潮", "CHIMAC", "Circle K", "樂膳", "川濃", "大快活", "譚仔", "楠天", "華御結"]
        )
        # laid out at the paper's scale: a mall of about a hundred metres
        xs = [p[0] for p in env.truth().walkable[0]]
        assert 80 < max(xs) - min(xs) < 200
        vm = env.venue_map()
        assert vm.frame == "image" and sorted(vm.names) == sorted(s.name for s in env.truth().shops)
    finally:
        env.close()


def test_caserne_world_builds_all_33_shops(venues):
    env = make(source="osm", osm_path=str(venues / "caserne.geojson"), osm_level=0)
    try:
        env.reset(0)
        truth = env.truth()
        assert len(truth.shops) == 33
        assert all(sum(1 for s in truth.signs if s.shop_id == shop.id and s.is_landmark) >= 1 for shop in truth.shops)
        assert "OpenStreetMap" in truth.attribution
    finally:
        env.close()


def test_procedural_world_is_seeded():
    a, b, c = (
        make(source="procedural", shops=10, seed=3),
        make(source="procedural", shops=10, seed=3),
        make(source="procedural", shops=10, seed=4),
    )
    try:
        names = lambda e: [s.name for s in e.truth().shops]
        for e in (a, b, c):
            e.reset(0)
        assert len(names(a)) == 10 and names(a) == names(b) and names(a) != names(c)
        assert np.array_equal(a.reset(1).rgb, b.reset(1).rgb)  # the same seed gives identical frames
    finally:
        for e in (a, b, c):
            e.close()


def test_observation_shapes_and_sensor_models(scene1):
    obs = scene1.reset(0)
    assert obs.rgb.shape == (480, 640, 3) and obs.rgb.dtype == np.uint8
    assert obs.depth.shape == (480, 640)
    finite = obs.depth[np.isfinite(obs.depth)]
    assert finite.min() >= 0.3 and finite.max() <= 20.0  # D455 range; beyond is NaN
    assert obs.intrinsics.hfov_deg == pytest.approx(70.5)
    assert obs.lidar_points.shape[1] == 3 and len(obs.lidar_points) > 1000
    # LiDAR hits stay inside the mall's walls (plus range noise)
    r = np.linalg.norm(obs.lidar_points[:, :2], axis=1)
    assert r.max() < 120


def test_ground_truth_visibility_matches_the_camera(scene1):
    sign = scene1.truth().landmark_signs[0]
    scene1.set_pose(sign.viewing_pose(4.0))
    visible = scene1.visible_signs(min_pixels=50)
    assert sign.id in visible and visible[sign.id] > 2000
    # the sign's centre projects where the segmentation shows it, at the right depth
    obs = scene1.set_pose(sign.viewing_pose(4.0))
    cam_T_world = np.linalg.inv(obs.world_T_camera)
    p = cam_T_world @ np.array([*sign.centre, 1.0])
    assert p[2] == pytest.approx(4.0, abs=0.6)  # in front, about 4 m along the (pitched) optical axis
    K = obs.intrinsics.matrix()
    u, v, _ = (K @ p[:3]) / p[2]
    assert 0 <= u < 640 and 0 <= v < 480
    assert obs.depth[int(v), int(u)] == pytest.approx(p[2], abs=0.3)
    # looking away: not visible
    away = sign.viewing_pose(4.0)
    scene1.set_pose(Pose2D(away.x, away.y, away.yaw + math.pi))
    assert sign.id not in scene1.visible_signs(min_pixels=1)


def _plain(text: str) -> str:
    import unicodedata

    decomposed = unicodedata.normalize("NFKD", text)
    return "".join(ch for ch in decomposed if not unicodedata.combining(ch) and not ch.isspace()).casefold()


def _read_rate(env, dist, angle):
    """Share of shop signs PP-OCR reads (>= 80% similar) from ``dist`` sign-widths-to-fill-the-view."""
    from sigframe.ocr import read_text

    hits = []
    fill = 2 * math.tan(math.radians(70.5 / 2))  # view width per metre of distance
    for sign in env.truth().landmark_signs:
        d = dist * max(4.0, 1.2 * sign.width / fill)  # near: the whole sign in view
        try:
            obs = env.set_pose(sign.viewing_pose(d, angle))
        except InputError:
            continue
        texts = read_text(obs.rgb[..., ::-1])
        best = max((fuzz.ratio(_plain(t.text), _plain(sign.text)) for t in texts), default=0)
        hits.append(best >= 80)
    return float(np.mean(hits)), len(hits)


def test_signs_are_legible_close_and_head_on_and_degrade_with_distance_and_angle():
    env = make(source="procedural", shops=12, seed=1)
    try:
        env.reset(0)
        close, n_close = _read_rate(env, 1.0, 0)
        far, _n_far = _read_rate(env, 6.0, 0)
        oblique, _n_obl = _read_rate(env, 1.0, 72)
        assert n_close >= 8
        assert close >= 0.5, close  # PP-OCR reads most generated signs up close
        assert far < close and oblique < close, (close, far, oblique)
    finally:
        env.close()


def test_robot_stops_at_walls_and_respects_speed_limit(scene1):
    obs = scene1.reset(0)
    start = scene1.true_pose()
    obs = scene1.step(VelocityCommand(5.0, 0.0), 1.0)  # asks for 5 m/s: gets 0.8
    moved = math.hypot(scene1.true_pose().x - start.x, scene1.true_pose().y - start.y)
    assert moved <= 0.8 + 1e-6
    for _ in range(100):  # drive straight for 100 s: into a wall, never through it
        obs = scene1.step(VelocityCommand(0.8, 0.0), 1.0)
    pose = scene1.true_pose()
    assert scene1.world.clearance(pose.x, pose.y) >= 0.3
    assert obs.meta["bumped"]
    # the body stops at the wall's face, not in the wall: the LiDAR at its centre sees the wall it
    # touches at a range the mapper keeps (beyond 0.2 m), so the map learns the wall
    hits = scene1.world.lidar_scan(pose)
    level = np.abs(hits[:, 2]) < 0.3
    assert np.hypot(hits[level, 0], hits[level, 1]).min() >= 0.28


def test_where_the_robot_may_stand_next_to_a_wall_the_lidar_sees_that_wall_no_nearer_than_its_radius():
    """Collisions are checked against what stands (a wall box runs past its segment's end; the outline is
    simplified when the walls are built), not against the walkable outline: Grand'Place k9, start 0, put a
    wall's end 0.24 m from a robot the clearance grid placed 0.31 m from the outline, and it was trapped."""
    osm = {"source": "osm", "osm_path": str(VENUES / "caserne.geojson"), "osm_level": "0"}
    env = make_env(world=osm, venue_map={"source": "generated"})
    try:
        env.reset(0)
        world, rng = env.world, np.random.default_rng(0)
        x0, y0, x1, y1 = env.plan.walkable.bounds
        nearest = []
        while len(nearest) < 60:
            x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
            if 0.3 <= world.clearance(x, y) < 0.36:  # as near a wall as the body may come
                hits = world.lidar_scan(Pose2D(x, y, 0.0))
                level = np.abs(hits[:, 2]) < 0.3
                nearest.append(float(np.hypot(hits[level, 0], hits[level, 1]).min()))
        assert min(nearest) >= 0.27, sorted(nearest)[:5]
    finally:
        env.close()


def test_path_command_reaches_a_waypoint(scene1):
    scene1.reset(0)
    p = scene1.true_pose()
    goal = (p.x + 2.0 * math.cos(p.yaw), p.y + 2.0 * math.sin(p.yaw))
    for _ in range(20):
        scene1.step(PathCommand((goal,)), 0.5)
    q = scene1.true_pose()
    assert math.hypot(q.x - goal[0], q.y - goal[1]) < 0.3


def test_pedestrians_walk_and_are_seen_by_lidar():
    env = make(source="scene2", pedestrians=6)
    try:
        env.reset(0)
        world = env.world
        ped = world.pedestrians[0]
        a, b = ped.position(0.0), ped.position(2.0)
        assert math.hypot(b[0] - a[0], b[1] - a[1]) > 1.0
        # stand 3 m from the pedestrian, with a line of sight, and scan
        x, y, _heading = ped.position(0.0)
        for ang in np.linspace(0, 2 * math.pi, 12, endpoint=False):
            rx, ry = x + 3 * math.cos(ang), y + 3 * math.sin(ang)
            if world.clearance(rx, ry) > 0.5:
                break
        world.set_state(0.0, Pose2D(rx, ry, 0.0))
        pts = world.lidar_scan(Pose2D(rx, ry, 0.0))
        d = np.hypot(pts[:, 0] - (x - rx), pts[:, 1] - (y - ry))
        assert np.sum(d < 0.35) > 5  # returns off the person
    finally:
        env.close()


def test_generated_venue_map_round_trips_through_the_parser(tmp_path, scene1):
    from sigframe.venue.image_map import parse_venue_image

    env = make(source="procedural", shops=10, seed=2)
    try:
        env.reset(0)
        vm = env.write_venue_map(tmp_path / "map.png")
        parsed = parse_venue_image(tmp_path / "map.png")
        # OCR may drop a space ("& Co" -> "&Co"): compare names without whitespace
        truth = {"".join(lm.name.split()): lm.position for lm in vm.landmarks}
        got = {"".join(lm.name.split()): lm.position for lm in parsed.landmarks}
        assert set(got) == set(truth)
        assert max(math.dist(got[n], truth[n]) for n in truth) < 8.0
    finally:
        env.close()


def test_sign_fonts_are_disjoint_from_prior_fonts():
    from sigframe.fonts import PRIOR_FONT_PACKAGES
    from sigframe_plugins.environments.sim_mall.signs import SIGN_FONTS, sign_fonts

    assert not {p.lower() for p, *_ in SIGN_FONTS} & {p.lower() for p in PRIOR_FONT_PACKAGES}
    assert len(sign_fonts()) == len(SIGN_FONTS)  # every listed font is installed


# ---------------------------------------------------------------- bad input


def test_start_pose_inside_a_wall(scene1):
    env = SimMall(SimMall.Params(world={"source": "scene1", "pedestrians": 0}, robot={"start": (1000.0, 0.0, 0.0)}))
    with pytest.raises(InputError, match=r"robot.start: \(1000, 0\) is in a wall or outside the walkable space"):
        env.reset(0)


def test_missing_sign_image(tmp_path):
    (tmp_path / "names.csv").write_text("file,name\nnope.png,Briketenia\n")
    env = make(sign_images=str(tmp_path))
    with pytest.raises(InputError, match="nope.png: sign image for 'Briketenia'"):
        env.reset(0)


def test_user_sign_image_replaces_the_generated_one(tmp_path):
    import cv2

    img = np.full((200, 600, 3), 255, np.uint8)
    cv2.putText(img, "Briketenia", (20, 130), cv2.FONT_HERSHEY_SIMPLEX, 2.6, (0, 0, 0), 7)
    cv2.imwrite(str(tmp_path / "Briketenia.png"), img)
    env = make(sign_images=str(tmp_path))
    try:
        env.reset(0)
        sign = next(s for s in env.truth().landmark_signs if s.text == "Briketenia")
        assert sign.style == "user:Briketenia.png"
    finally:
        env.close()


def _geojson(tmp_path, features):
    path = tmp_path / "m.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))
    return path


def _poly(props, x0, y0, x1, y1):
    k = 1e-5  # ~1 m
    ring = [[x0 * k, y0 * k], [x1 * k, y0 * k], [x1 * k, y1 * k], [x0 * k, y1 * k], [x0 * k, y0 * k]]
    return {"type": "Feature", "properties": props, "geometry": {"type": "Polygon", "coordinates": [ring]}}


def test_level_with_no_rooms(tmp_path):
    path = _geojson(tmp_path, [_poly({"indoor": "corridor", "level": "0"}, 0, 0, 30, 6)])
    env = make(source="osm", osm_path=str(path), osm_level=0)
    with pytest.raises(InputError, match="level 0 has no rooms"):
        env.reset(0)


def test_overlapping_degenerate_and_tiny_rooms_are_handled(tmp_path, caplog):
    bowtie = {
        "type": "Feature",
        "properties": {"indoor": "room", "level": "0", "name": "Bow", "shop": "x"},
        "geometry": {
            "type": "Polygon",
            "coordinates": [[[0, 7e-5], [8e-5, 14e-5], [8e-5, 7e-5], [0, 14e-5], [0, 7e-5]]],
        },
    }
    path = _geojson(
        tmp_path,
        [
            _poly({"indoor": "corridor", "level": "0"}, 0, 0, 40, 6),
            _poly({"indoor": "room", "level": "0", "name": "Alpha", "shop": "x"}, 10, 6, 20, 14),
            _poly({"indoor": "room", "level": "0", "name": "Beta", "shop": "x"}, 15, 6, 26, 14),  # overlaps Alpha
            _poly({"indoor": "room", "level": "0", "name": "Speck", "shop": "x"}, 30, 6, 30.5, 6.5),  # tiny
            bowtie,
        ],
    )
    env = make(source="osm", osm_path=str(path), osm_level=0)
    try:
        env.reset(0)
        names = sorted(s.name for s in env.truth().shops)
        assert "Alpha" in names and "Beta" in names  # overlapping rooms both keep a front
        assert "Speck" not in names and "skipped" in caplog.text
    finally:
        env.close()


def test_a_shop_fronts_the_concourse_not_the_narrow_gap_along_its_longer_side():
    """Grand'Place's library: its long side faces a 1.3 m gap left by closing the open-air mall's
    outline, its short corner (two nearly collinear OSM segments) the concourse; the sign goes on
    the corner, where the floor can read it."""
    from shapely.geometry import Polygon, box

    from sigframe_plugins.environments.sim_mall.floorplan import _attach_shops

    shop = Polygon([(0, 4), (2.0, 2.05), (4, 0), (20, 0), (20, 30), (0, 30)])
    gap = box(4, -1.3, 22, 0)  # below the long side
    concourse = Polygon([(-12, -12), (4, -12), (4, 0), (2.0, 2.05), (0, 4), (-12, 4)])
    walkable = concourse.union(gap)
    plan = _attach_shops("library", walkable, [("w1", "Library", shop)], None)
    front = plan.shops[0].front
    assert front.length == pytest.approx(math.hypot(4.0, 4.0), abs=0.1)  # one stretch, not two
    nx_, ny_ = plan.shops[0].inward
    assert nx_ < -0.3 and ny_ < -0.3  # facing the concourse, south-west

    # with the gap as wide as a corridor, the long side wins again
    plan = _attach_shops("library", concourse.union(box(4, -6, 22, 0)), [("w1", "Library", shop)], None)
    assert plan.shops[0].front.length == pytest.approx(16.0, abs=0.1)
    assert plan.shops[0].inward[1] == pytest.approx(-1.0, abs=0.01)


def test_grand_place_level1_world(venues):
    env = make(source="osm", osm_path=str(venues / "grand-place.geojson"), osm_level=1)
    try:
        env.reset(0)
        assert len(env.truth().shops) >= 90  # 97 shop rooms on level 1
    finally:
        env.close()


# ---------------------------------------------------------------- open world: venue maps showing some shops


def make_env(world, venue_map=None):
    params = {"world": {"pedestrians": 0, **world}}
    if venue_map is not None:
        params["venue_map"] = venue_map
    return SimMall(SimMall.Params(**params))


def test_landmark_count_shows_a_seeded_spread_subset_of_the_shops():
    from shapely.geometry import Polygon

    from sigframe_plugins.environments.sim_mall.venue_gen import spread_selection

    osm = {"source": "osm", "osm_path": str(VENUES / "caserne.geojson"), "osm_level": "0", "pedestrians": 0}
    env = make_env(world=osm, venue_map={"source": "generated", "landmark_count": 11})
    again = make_env(world=osm, venue_map={"source": "generated", "landmark_count": 11})
    other = make_env(world={**osm, "seed": 5}, venue_map={"source": "generated", "landmark_count": 11})
    try:
        names = sorted(env.venue_map().names)
        assert len(names) == 11 and names == sorted(again.venue_map().names)
        assert names != sorted(other.venue_map().names)  # the seed chooses
        shops = env.truth().shops
        assert len(shops) == 33 and set(names) < {s.name for s in shops}  # the others stay in the world
        centres = {s.name: np.array(Polygon(s.polygon).representative_point().coords[0]) for s in shops}

        def min_gap(chosen):
            pts = np.array([centres[n] for n in chosen])
            d = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(len(pts)) * 1e9
            return d.min()

        rng = np.random.default_rng(0)
        random_gaps = [min_gap(rng.choice(sorted(centres), 11, replace=False)) for _ in range(200)]
        assert min_gap(names) > np.percentile(random_gaps, 90)  # spread, not clustered
    finally:
        for e in (env, again, other):
            e.close()
    assert spread_selection(np.zeros((3, 2)), 3, np.random.default_rng(1)) == [0, 1, 2]


def test_landmark_count_on_the_papers_venue_map_and_its_bounds():
    env = make_env(world={"source": "scene2", "pedestrians": 0}, venue_map={"source": "paper", "landmark_count": 4})
    try:
        assert len(env.venue_map().landmarks) == 4 and len(env.truth().shops) >= 45  # the mall keeps every shop
    finally:
        env.close()
    too_many = make_env(
        world={"source": "scene2", "pedestrians": 0}, venue_map={"source": "paper", "landmark_count": 40}
    )
    try:
        with pytest.raises(InputError, match="landmark_count: 40 is more than the 9 shops of scene2 the venue map"):
            too_many.venue_map()
    finally:
        too_many.close()
    for bad in (0, -3):
        with pytest.raises(ValidationError, match="landmark_count"):
            make_env({"source": "procedural"}, {"source": "generated", "landmark_count": bad})


def test_sim_show_writes_world_json(tmp_path, cli):
    res = cli(
        "sim",
        "show",
        REPO / "examples" / "sim-caserne.yaml",
        "--out",
        tmp_path / "world.png",
        "--set",
        "environment.params.venue_map.landmark_count=11",
    )
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "world.json").read_text(encoding="utf-8"))
    assert doc["shops"] == 33 and doc["landmarks"] == 11 and doc["signs"] >= 33 and doc["walkable_m2"] > 1000
    assert (tmp_path / "world.png").stat().st_size > 50_000


# ---------------------------------------------------------------- open world: the paper's venues as malls


def test_the_papers_venues_are_malls_full_of_other_shops():
    from shapely.geometry import Point, Polygon

    env = make_env({"source": "scene2"})
    again = make_env({"source": "scene2"})
    try:
        truth, venue = env.truth(), env.venue_map()
        names = [s.name for s in truth.shops]
        landmarks = set(venue.names)
        assert len(venue.landmarks) == 9 and landmarks <= set(names)
        assert len(names) >= 45 and len(set(names)) == len(names)
        assert names == [s.name for s in again.truth().shops]  # seeded
        others = [n for n in names if n not in landmarks]
        folded = {"".join(n.split()).casefold() for n in landmarks}
        assert not any("".join(n.split()).casefold() in folded for n in others)  # no landmark name off the map
        hard = [
            n
            for n in others
            if any(
                n != lm and (n.startswith(lm) or set(n) & set(lm) - {" "})
                for lm in landmarks
                if any(ord(c) > 0x2E80 for c in lm) or n.startswith(lm)
            )
        ]
        assert hard, "some off-map shops share characters or a chain name with a landmark"
        walkable = Polygon(truth.walkable[0], [h for h in truth.holes])
        for sign in (s for s in truth.signs if s.is_landmark):  # shop signs face walkable space
            x, y, _ = sign.centre
            assert walkable.buffer(0.05).contains(Point(x + 1.0 * sign.normal[0], y + 1.0 * sign.normal[1])), sign.id
    finally:
        env.close()
        again.close()


def test_a_robot_driving_along_a_mall_corridor_sees_passed_signs_at_grazing_angles():
    env = make_env({"source": "scene2"})
    try:
        env.reset(0)
        truth = env.truth()
        grazing = []
        for sign in [s for s in truth.signs if s.is_landmark][:40]:
            x, y, _ = sign.centre
            nx_, ny_ = sign.normal
            along = np.array([-ny_, nx_])
            for side in (1.0, -1.0):  # in the corridor, 3 m out from the front and 8 m along it, looking back
                px, py = np.array([x, y]) + 3.0 * np.array([nx_, ny_]) + side * 8.0 * along
                yaw = math.atan2(-side * along[1], -side * along[0])
                try:
                    env.set_pose(Pose2D(px, py, yaw))
                except InputError:
                    continue
                if env.visible_signs(min_pixels=80).get(sign.id):
                    to_robot = np.array([px - x, py - y])
                    grazing.append(math.degrees(math.acos(np.dot(to_robot, (nx_, ny_)) / np.linalg.norm(to_robot))))
            if len(grazing) >= 3:
                break
        assert grazing and max(grazing) > 60.0, grazing
    finally:
        env.close()


def test_a_procedural_mall_too_small_for_its_shops_grows():
    env = make_env({"source": "procedural", "shops": 40, "seed": 12}, {"source": "generated", "landmark_count": 9})
    try:
        assert len(env.truth().shops) == 40 and len(env.venue_map().landmarks) == 9
    finally:
        env.close()


def test_every_seed_of_the_paper_malls_builds_and_keeps_its_shops():
    """Some seeds' wings leave too few shop units (scene2 seeds 5 and 18 did): the layout is spread, not refused."""
    for source, least in (("scene1", 4 * 5), ("scene2", 45)):
        for seed in range(20):
            env = make_env({"source": source, "seed": seed})
            try:
                assert len(env.plan.shops) >= least, (source, seed)
            finally:
                env.close()


@pytest.mark.parametrize("config", sorted((REPO / "examples" / "open-world").glob("*.yaml")), ids=lambda p: p.stem)
def test_open_world_suite_configs_validate(config):
    from sigframe.config import load_config

    cfg = load_config(config)
    assert cfg.components["environment"].params.world.layout == "mall" or "mall" not in config.stem


def test_double_sided_blade_signs_read_the_right_way_round_from_both_sides():
    spotter = default_registry().build("spotter", "ppocr")
    env = make_env({"source": "scene2"})
    try:
        env.reset(0)
        read = []
        for blade in [s for s in env.truth().signs if s.id.startswith("blade_")]:
            x, y, _ = blade.centre
            n = np.array(blade.normal)
            views = []
            for side in (1.0, -1.0):
                p = np.array([x, y]) + side * 4.0 * n
                try:
                    views.append(env.set_pose(Pose2D(p[0], p[1], math.atan2(-side * n[1], -side * n[0]))).rgb)
                except InputError:
                    break
            if len(views) < 2:
                continue
            scores = [
                max((fuzz.ratio(r.text.casefold(), blade.text.casefold()) for r in spotter.spot(v)), default=0)
                for v in views
            ]
            read.append(scores)
            if len(read) >= 3:
                break
        assert read and any(min(s) >= 80 for s in read), read  # the same name, readable from either side
    finally:
        env.close()
