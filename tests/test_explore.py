"""Exploration (paper IV-C, Algorithm 1): mapping, frontiers, viewpoints, alignment, utilities, episodes."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from sigframe import default_registry
from sigframe.agent import place_viewpoint
from sigframe.agent.coverage import CameraCoverage
from sigframe.alignment import Similarity2D, venue_to_right_handed
from sigframe.errors import ConfigError
from sigframe.mapping import FREE, OCCUPIED, OccupancyGrid
from sigframe.types import Frontier, Pose2D, Viewpoint

REG = default_registry()


def room_grid():
    """A 20 x 10 m grid: a known free room 0-10 m, walls around it except an opening to unknown at x = 10."""
    g = OccupancyGrid.empty((0, 0, 20, 10), 0.1)
    lo = g.log_odds
    lo[:, :100] = -2.0  # free
    lo[:2, :100] = lo[-2:, :100] = 3.0  # walls top and bottom
    lo[:, :2] = 3.0
    lo[:30, 98:100] = lo[70:, 98:100] = 3.0  # wall at x = 10 with a 4 m doorway (y 3-7)
    return g


@pytest.mark.parametrize("name", ["grid", "rrt"])
def test_frontier_detection_on_a_known_grid(name):
    g = room_grid()
    frontiers = REG.build("frontier_detector", name).detect(g, Pose2D(5, 5, 0))
    assert frontiers, name
    for f in frontiers:  # every frontier is in the doorway, with unknown space beyond
        assert 9.0 <= f.xy[0] <= 10.5 and 2.5 <= f.xy[1] <= 7.5, (name, f)
        assert f.gain > 5.0


def test_the_camera_gain_tells_a_corridor_going_on_from_a_notch_with_unknown_behind_its_wall():
    from sigframe.types import CameraIntrinsics, RobotSpec

    g = OccupancyGrid.empty((0, 0, 30, 20), 0.1)
    lo = g.log_odds
    lo[40:80, :200] = -2.0  # a corridor y 4-8 m, x 0-20 m, going on into the unknown at x = 20
    lo[38:40, :200] = lo[80:82, :200] = 3.0  # its walls
    lo[80:82, 80:100] = -2.0  # a 2 m gap in the top wall at x 8-10 ...
    lo[80:92, 78:80] = lo[80:92, 100:102] = lo[90:92, 78:102] = 3.0  # ... into a 1 m notch, its walls mapped
    lo[80:90, 80:100] = 0.0  # the notch unseen; behind it, the shop, unknown
    robot = RobotSpec(0.3, 0.8, 1.0, CameraIntrinsics.from_hfov(64, 48, 70.5), np.eye(4), np.eye(4))

    def gains(gain, **params):
        found = REG.build("frontier_detector", "grid", gain=gain, robot=robot, **params).detect(g, Pose2D(5, 6, 0))
        corridor = [f.gain for f in found if f.xy[0] > 19]
        notch = [f.gain for f in found if 7.5 < f.xy[0] < 10.5 and f.xy[1] > 7.5]
        assert len(found) == len(corridor) + len(notch) and len(corridor) == 1, (gain, found)
        return corridor[0], notch

    corridor, notch = gains("around")
    assert len(notch) == 1 and corridor / notch[0] < 2.5  # the square round the notch counts the shop behind it
    corridor, notch = gains("camera")
    assert corridor == pytest.approx(math.pi * 70.5 / 360 * 8.0**2, rel=0.05)  # the whole view is unknown
    assert notch == []  # its wall stops the view: under min_gain_m2 (1 m^2) of it is unknown
    _, notch = gains("camera", min_gain_m2=0.0)
    assert len(notch) == 1 and notch[0] < 2.0
    with pytest.raises(ConfigError, match="robot's camera"):
        REG.build("frontier_detector", "grid", gain="camera").detect(g, Pose2D(5, 6, 0))


def test_no_frontiers_in_a_closed_room():
    g = room_grid()
    g.log_odds[30:70, 98:100] = 3.0  # close the door
    assert REG.build("frontier_detector", "grid").detect(g, Pose2D(5, 5, 0)) == []


def test_mapper_builds_free_and_occupied_and_drops_moving_points():
    from sigframe.types import CameraIntrinsics, Observation

    mapper = REG.build("mapper", "occupancy", extent_m=40)
    K = CameraIntrinsics.from_hfov(64, 48, 70)

    def scan(t, person_x):
        ang = np.linspace(-math.pi, math.pi, 720, endpoint=False)
        wall = np.stack(
            [
                5 * np.cos(ang) / np.maximum(np.abs(np.cos(ang)), np.abs(np.sin(ang))),
                5 * np.sin(ang) / np.maximum(np.abs(np.cos(ang)), np.abs(np.sin(ang))),
                np.zeros_like(ang),
            ],
            axis=1,
        )  # a 10 m square room, at LiDAR height
        person = np.array([[person_x, 0.0, 0.0], [person_x, 0.05, 0.1]])
        pts = np.vstack([wall, person]).astype(np.float32)
        T = np.eye(4)
        T[2, 3] = 0.9
        return Observation(t, Pose2D(0, 0, 0), None, None, K, np.eye(4), pts, T)

    for k in range(4):
        mapper.integrate(scan(float(k), person_x=1.5 + 0.8 * k))  # a person walking away
    g = mapper.grid
    assert g.state_at((5.02, 0.3)) == OCCUPIED  # the wall
    assert g.state_at((2.0, 2.0)) == FREE
    assert all(g.state_at((1.5 + 0.8 * k, 0.0)) != OCCUPIED for k in range(4))  # the person left no trace
    assert mapper.dynamic_points_removed > 0
    # the box the mapper keeps gives the window a scan of the whole grid gives
    kept = g.known_window()
    g.known_box = None
    assert g.known_window() == kept and kept[0].stop - kept[0].start < g.shape[0]


def corridor_scan(t: float, x: float):
    """A LiDAR scan at (x, 0) in an endless 6 m wide corridor along x (walls at y = -3 and 3)."""
    from sigframe.types import CameraIntrinsics, Observation

    along = np.arange(-24.0, 24.0, 0.1)
    wall = np.concatenate([np.stack([along, np.full_like(along, s), np.zeros_like(along)], 1) for s in (-3.0, 3.0)])
    ax, ay = np.meshgrid(along, np.arange(-2.8, 2.9, 0.4))
    floor = np.stack([ax.ravel(), ay.ravel(), np.full(ax.size, -0.9)], 1)
    wall = np.concatenate([wall, floor])
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, 0.9
    K = CameraIntrinsics.from_hfov(64, 48, 70)
    return Observation(t, Pose2D(x, 0, 0), None, None, K, np.eye(4), wall.astype(np.float32), T)


def test_the_map_grows_past_its_first_extent_and_keeps_what_it_knew():
    """A venue longer than the map's first extent (or a start near its end) must not end the map there:
    the robot would see no frontier past the edge and report `explored` with the rest unseen."""
    mapper = REG.build("mapper", "occupancy", extent_m=30, grow_m=20)
    for t in (0.0, 0.1):  # two scans: an obstacle counts once a second scan sees it too
        mapper.integrate(corridor_scan(t, 0.0))
    first = mapper.grid
    assert first.state_at((0.0, 3.02)) == OCCUPIED and first.state_at((5.0, 0.0)) == FREE
    for k, x in enumerate(np.arange(0.0, 80.0, 2.0)):
        mapper.integrate(corridor_scan(1.0 + k, float(x)))
    g = mapper.grid
    assert g.origin[0] < -20 and g.origin[0] + g.shape[1] * g.resolution > 100  # grown on both sides of x
    assert g.state_at((0.0, 3.02)) == OCCUPIED and g.state_at((5.0, 0.0)) == FREE  # where they were
    assert g.state_at((75.0, 3.02)) == OCCUPIED and g.state_at((95.0, 0.0)) == FREE
    fronts = REG.build("frontier_detector", "grid").detect(g, Pose2D(78.0, 0.0, 0.0))
    assert any(f.xy[0] > 95 for f in fronts)  # the corridor goes on: a frontier at its mapped end
    kept = g.known_window()
    g.known_box = None
    assert g.known_window() == kept  # the known box moved with the cells

    fixed = REG.build("mapper", "occupancy", extent_m=30, grow_m=0)
    for k, x in enumerate(np.arange(0.0, 40.0, 2.0)):
        fixed.integrate(corridor_scan(float(k), float(x)))
    assert fixed.grid.shape == (300, 300)  # 30 m at 0.1 m


def test_walls_grazed_by_rays_stay_walls_with_keep_walls_share():
    """Driving along a corridor, the rays that reach a side wall far ahead run within a cell of it for their
    last metre: they cleared the wall's cells, leaving gaps that read as frontiers (the robot came back to
    them again and again). With mapper keep_walls_share those cells stay occupied."""
    from sigframe.types import CameraIntrinsics, Observation

    K = CameraIntrinsics.from_hfov(64, 48, 70)
    az = np.linspace(-math.pi, math.pi, 512, endpoint=False)  # a 512-step spinning LiDAR, two channels
    sin = np.sin(az)
    reach = 1.47 / np.maximum(np.abs(sin), 1e-9)  # walls at y = -1.47 and 1.47: inside a 0.1 m cell, near its edge
    seen = reach < 25.0
    rng = np.random.default_rng(0)

    def scan(t: float, x: float) -> Observation:
        r = reach[seen] + rng.normal(0, 0.01, seen.sum())
        pts = np.stack([r * np.cos(az[seen]), r * np.sin(az[seen]), np.zeros(seen.sum())], 1)
        T = np.eye(4)
        T[0, 3], T[2, 3] = x, 0.9
        pts = np.concatenate([pts, pts + [0.0, 0.0, 0.4]]).astype(np.float32)
        return Observation(t, Pose2D(x, 0, 0), None, None, K, np.eye(4), pts, T)

    def drive(share: float):
        mapper = REG.build("mapper", "occupancy", extent_m=60, keep_walls_share=share)
        for k, x in enumerate(np.arange(0.0, 20.0, 0.25)):
            mapper.integrate(scan(0.1 * k, float(x)))
        g = mapper.grid
        walls = [
            any(g.state_at((x, y)) == OCCUPIED for y in (s * 1.45, s * 1.55))
            for x in np.arange(0, 20, 0.1)
            for s in (-1, 1)
        ]
        fronts = [f for f in REG.build("frontier_detector", "grid").detect(g, Pose2D(20, 0, 0)) if -2 < f.xy[0] < 22]
        return float(np.mean(walls)), fronts

    kept, fronts = drive(0.15)
    assert kept == 1.0 and fronts == []  # an unbroken wall on both sides, no frontier along the corridor
    carved, fronts = drive(0.0)
    assert carved < 0.7 and fronts  # the defect the option removes (the default keeps the old map)


def test_viewpoint_placement():
    g = room_grid()
    pose = place_viewpoint(np.array([9.8, 5.0, 3.0]), np.array([-1.0, 0.0]), g, 3.0)
    assert pose is not None and pose.x == pytest.approx(6.8) and pose.y == pytest.approx(5.0)
    assert pose.yaw == pytest.approx(0.0)  # facing the sign at +x
    assert place_viewpoint(np.array([9.8, 5.0, 3.0]), np.array([1.0, 0.0]), g, 3.0) is None  # behind it: unknown


@pytest.mark.parametrize("name", ["magsac", "ransac", "kalman"])
def test_alignment_recovers_a_known_similarity_under_outliers(name):
    rng = np.random.default_rng(0)
    true = Similarity2D(0.09, math.radians(25), (12.0, -7.0))
    map_xy = rng.uniform(0, 1500, (9, 2))
    world = true.apply(map_xy) + rng.normal(0, 0.3, (9, 2))
    world[2] += (40.0, -25.0)  # a wrong recognition
    world[6] += (-30.0, 35.0)
    T = REG.build("aligner", name).fit(map_xy, world)
    assert T is not None
    assert T.scale == pytest.approx(0.09, rel=0.03)
    assert math.degrees(T.theta) == pytest.approx(25, abs=2)
    assert T.inliers == 7
    good = [i for i in range(9) if i not in (2, 6)]
    assert np.abs(T.apply(map_xy[good]) - true.apply(map_xy[good])).max() < 1.5


def test_the_kalman_alignment_converges_as_landmarks_arrive_and_drops_a_false_one():
    rng = np.random.default_rng(1)
    true = Similarity2D(0.09, math.radians(-40), (5.0, 20.0))
    map_xy = rng.uniform(0, 1200, (8, 2))
    world = true.apply(map_xy) + rng.normal(0, 1.0, (8, 2))
    world[4] += (35.0, 10.0)  # the fifth recognition is another shop's sign
    kalman = REG.build("aligner", "kalman", landmark_sigma_m=2.0)
    far = np.array([[1500.0, 1500.0]])
    stds = []
    for k in range(2, 9):
        T = kalman.fit(map_xy[:k], world[:k], map_xy)
        stds.append(float(T.position_std(far)[0]))
        assert T.outliers == ((4,) if k > 4 else ())  # judged once four others agree
    assert all(b <= a + 1e-3 for a, b in zip(stds, stds[1:])) and stds[-1] < 0.5 * stds[0]  # knows more and more
    assert T.scale == pytest.approx(0.09, rel=0.03) and math.degrees(T.theta) == pytest.approx(-40, abs=2)
    assert T.inliers == 7 and np.isfinite(T.position_std(far)).all()
    # a false landmark among the first two does not poison the rest
    swapped = kalman.fit(map_xy[[4, 0, 1, 2, 3]], world[[4, 0, 1, 2, 3]], map_xy)
    assert swapped.outliers == (0,)
    # a venue map distorted by several metres everywhere: its true landmarks are not outliers
    bent = true.apply(map_xy) + rng.normal(0, 6.0, (8, 2))
    assert REG.build("aligner", "kalman", landmark_sigma_m=2.0).fit(map_xy, bent, map_xy).outliers == ()


def test_a_distorted_venue_maps_places_far_from_every_anchor_are_known_to_be_loose():
    # four landmarks at a 100 m mall's corners fit the map; its middle is drawn 15 m off (a smooth bend)
    map_xy = np.array([[0.0, 0.0], [1000.0, 0.0], [1000.0, 1000.0], [0.0, 1000.0], [500.0, 500.0]])
    world = 0.1 * map_xy + np.array([[0, 0], [0, 0], [0, 0], [0, 0], [15.0, 0]])
    plain = REG.build("aligner", "kalman").fit(map_xy[:4], world[:4], map_xy)
    loose = REG.build("aligner", "kalman", distortion_per_m=0.2).fit(map_xy[:4], world[:4], map_xy)
    err = float(np.linalg.norm(plain.apply(map_xy[4:])[0] - world[4]))
    assert err == pytest.approx(15.0, abs=0.5)
    std = float(plain.position_std(map_xy[4:])[0])
    assert std < err / 5  # sure of a place it has 15 m wrong
    far = float(loose.position_std(map_xy[4:])[0])
    assert far == pytest.approx(math.hypot(std, 0.2 * math.hypot(50.0, 50.0)), rel=0.01)
    assert far > err / 2  # the error is within two of its standard deviations
    # at an anchor nothing is added
    assert loose.position_std(map_xy[:1]) == pytest.approx(plain.position_std(map_xy[:1]))


def test_a_residual_bend_is_sure_beside_the_landmarks_and_falls_back_to_its_prior_far_from_them():
    from sigframe.alignment import ResidualBend

    inputs = np.array([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]])
    residuals = np.array([[4.0, 0.0], [4.0, 0.0], [4.0, 0.0]])  # the map is drawn 4 m off there
    bend = ResidualBend.fit(inputs, residuals, std_m=5.0, length_m=30.0, noise_m=1.0)
    near, far = np.array([[5.0, 5.0]]), np.array([[300.0, 0.0]])
    assert bend.mean(near)[0] == pytest.approx([4.0, 0.0], abs=0.3) and bend.variance(near)[0] < 1.0
    assert bend.mean(far)[0] == pytest.approx([0.0, 0.0], abs=1e-6) and bend.variance(far)[0] == pytest.approx(25.0)
    T = Similarity2D(1.0, 0.0, (0.0, 0.0), covariance=np.zeros((4, 4)), bend=bend)
    assert T.place(near)[0] == pytest.approx(T.apply(near)[0] + bend.mean(near)[0])
    assert T.position_std(far)[0] == pytest.approx(5.0)  # the prior, with the similarity known exactly
    assert Similarity2D(1.0, 0.0, (0.0, 0.0)).place(near)[0] == pytest.approx(near[0])  # no bend: apply


def test_a_bend_model_keeps_a_far_bent_landmark_and_drops_a_false_one_beside_the_others():
    """Five landmarks within 40 m, a sixth 120 m off where the map is drawn 20-40 m wrong, and a seventh,
    another shop's sign, read 20 m from where the map puts it among the five. The plain filter keeps the
    false one whenever the bend is large (its gate takes the spread of every residual); a bend model judges
    the seventh by the five beside it and the sixth by how bent the map may be far from them."""
    plain_caught = []
    for seed in range(4):
        for bend in (20.0, 30.0, 40.0):
            rng = np.random.default_rng(seed)
            true = Similarity2D(0.1, math.radians(20), (5.0, -3.0))
            map_xy = np.vstack([rng.uniform(0, 400, (5, 2)), [[1300.0, 200.0]], [[250.0, 250.0]]])
            world = true.apply(map_xy) + rng.normal(0, 0.5, (7, 2))
            world[5] += (0.0, bend)
            world[6] += (20.0, 0.0)
            bent = REG.build("aligner", "kalman", min_agreeing=3, bend_std_fraction=0.1)
            assert bent.fit(map_xy, world, map_xy).outliers == (6,), (seed, bend)
            T = bent.fit(map_xy[:6], world[:6], map_xy)
            assert T.outliers == ()  # the far one is true
            plain = REG.build("aligner", "kalman", min_agreeing=3, distortion_per_m=0.2)
            plain_caught.append(plain.fit(map_xy, world, map_xy).outliers == (6,))
    assert not all(plain_caught)  # what the bend model is for


def test_a_loosely_placed_next_landmark_is_not_retired_by_looking_round_its_place():
    from types import SimpleNamespace

    from sigframe.types import CameraIntrinsics

    venue, route, venue_xy = _line_venue()  # L2 predicted at (20, 0)
    grid, K = _corridor_grid(), CameraIntrinsics.from_hfov(640, 480, 70)
    anchors = np.array([[0.0, 0.0], [10.0, 0.0]])
    coverage = CameraCoverage(8.0)
    for yaw in np.linspace(0, 2 * math.pi, 8, endpoint=False):
        coverage.observe(grid, _camera_at(18.0, 0.0, yaw), K)
    far = Pose2D(2.0, 0.0, 0.0)
    retired = {}
    for distortion in (0.0, 0.5):  # L2 10 m from the nearest anchor: std about 0 or 5 m
        T = Similarity2D(0.1, 0.0, (0.0, 0.0), covariance=np.eye(4) * 1e-8, anchors=anchors, distortion=distortion)
        agent = _bare_agent(
            venue, route, venue_xy, subgoal_retire_seen=0.6, subgoal_patience_s=None, subgoal_retire_max_std_m=3.0
        )
        agent.parts.mapper, agent.coverage = SimpleNamespace(grid=grid), coverage
        _subgoal(agent, "L1", {"L0", "L1"}, T, far, 10.0)
        retired[distortion] = [name for _, name in agent.retired]
        assert agent.subgoal_std == pytest.approx(5.0 * (distortion > 0), abs=0.05)
    assert retired == {0.0: ["shop2"], 0.5: []}


def test_the_agent_forgets_a_landmark_the_alignment_judges_false():
    from types import SimpleNamespace

    from sigframe.signage import SignageMap, TextInstance

    venue, route, venue_xy = _line_venue()  # L0..L4, 10 m apart once aligned at 0.1
    agent = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None, subgoal_max_std_m=None)
    agent.parts = SimpleNamespace(
        aligner=REG.build("aligner", "kalman", landmark_sigma_m=1.0), fusion=SimpleNamespace(instances=[])
    )
    agent.signage, agent._rejected, agent.dropped = SignageMap(), set(), []
    # four landmarks agree (0.1 m per map unit); L3's sign was another shop's, 25 m from where L3 is drawn
    where = {"L0": (0.0, 0.0), "L1": (10.0, 0.0), "L2": (20.0, 0.0), "L4": (40.0, 0.0), "L3": (8.0, 25.0)}
    for k, (lid, xy) in enumerate(where.items()):
        agent.signage.update(f"shop{lid[1]}", TextInstance(k, np.array([*xy, 2.5]), np.ones(2), None), 0.9, 1.0)
        agent.found[lid] = np.array(xy)
    agent.last_id = "L3"
    agent._align(Pose2D(0.0, 0.0, 0.0), 50.0)
    assert set(agent.found) == {"L0", "L1", "L2", "L4"} and "shop3" not in agent.signage.entries
    assert agent.dropped == [(50.0, "shop3")] and ("shop3", 4) in agent._rejected and agent.last_id == "L4"
    assert agent.alignment.apply(venue_xy["L3"])[0] == pytest.approx([30.0, 0.0], abs=0.5)  # where to look again
    assert agent._suspects == {}  # dropped for good (run.restore_dropped is off)


def test_a_dropped_landmark_comes_back_once_more_landmarks_agree_with_its_sign():
    from types import SimpleNamespace

    from sigframe.signage import SignageMap, TextInstance

    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None, subgoal_max_std_m=None, restore_dropped=True)
    agent.parts = SimpleNamespace(
        aligner=REG.build("aligner", "kalman", landmark_sigma_m=1.0), fusion=SimpleNamespace(instances=[])
    )
    agent.signage, agent._rejected, agent.dropped = SignageMap(), set(), []
    where = {"L0": (0.0, 0.0), "L1": (10.0, 0.0), "L3": (30.0, 0.0)}
    for k, (lid, xy) in enumerate(where.items()):
        agent.signage.update(f"shop{lid[1]}", TextInstance(k, np.array([*xy, 2.5]), np.ones(2), None), 0.9, 1.0)
        agent.found[lid] = np.array(xy)
    agent.last_id = "L3"
    agent._drop_landmark("L3", 20.0)  # judged false on too little (say, a more distorted early fit)
    agent._align(Pose2D(0.0, 0.0, 0.0), 21.0)  # two found and one dropped: too few agree to judge it again
    assert "L3" in agent._suspects and set(agent.found) == {"L0", "L1"}
    agent.signage.update("shop4", TextInstance(9, np.array([40.0, 0.0, 2.5]), np.ones(2), None), 0.9, 30.0)
    agent.found["L4"] = np.array([40.0, 0.0])
    agent._align(Pose2D(0.0, 0.0, 0.0), 30.0)  # four agree, L3's sign among them: it was right after all
    assert set(agent.found) == {"L0", "L1", "L3", "L4"} and agent._suspects == {}
    assert agent.restored == [(30.0, "shop3")] and "shop3" in agent.signage.entries and agent._rejected == set()
    # a false one stays out: fitted, refused again
    agent.signage.update("shop2", TextInstance(12, np.array([8.0, 25.0, 2.5]), np.ones(2), None), 0.9, 40.0)
    agent.found["L2"] = np.array([8.0, 25.0])
    for t in (41.0, 42.0):
        agent._align(Pose2D(0.0, 0.0, 0.0), t)
    assert "L2" in agent._suspects and "L2" not in agent.found and agent.restored == [(30.0, "shop3")]


def test_weakly_recognised_landmarks_do_not_anchor_the_venue_map_until_a_view_scores_them_higher():
    from types import SimpleNamespace

    from sigframe.signage import SignageMap, TextInstance

    venue, route, venue_xy = _line_venue()  # L0..L4, 10 m apart once aligned at 0.1
    pose = Pose2D(0.0, 0.0, 0.0)

    def read(agent, lid, xy, score, t):
        agent.signage.update(
            f"shop{lid[1]}", TextInstance(int(lid[1]), np.array([*xy, 2.5]), np.ones(2), None), score, t
        )
        agent.found[lid] = np.array(xy)
        agent.last_id = lid

    def agent_with(anchor_min_score):
        agent = _bare_agent(
            venue, route, venue_xy, subgoal_patience_s=None, subgoal_max_std_m=None, anchor_min_score=anchor_min_score
        )
        agent.parts = SimpleNamespace(
            aligner=REG.build("aligner", "kalman", landmark_sigma_m=1.0, min_agreeing=3),
            fusion=SimpleNamespace(instances=[]),
        )
        agent.signage, agent._rejected, agent.dropped = SignageMap(), set(), []
        agent.id_of_name = {lm.name: lm.id for lm in venue.landmarks}
        read(agent, "L0", (0.0, 0.0), 0.9, 1.0)
        read(agent, "L3", (8.0, 25.0), 0.52, 2.0)  # a weak match of another shop's sign, 25 m off the line
        read(agent, "L1", (10.0, 0.0), 0.9, 3.0)
        agent._align(pose, 10.0)
        return agent

    agent = agent_with(0.55)
    assert set(agent.anchors) == {"L0", "L1"} and set(agent.found) == {"L0", "L1", "L3"}
    assert agent.alignment.apply(venue_xy["L4"])[0] == pytest.approx([40.0, 0.0], abs=1.5)  # two points, a prior
    assert agent.next_id == "L2" and agent.dropped == []  # two anchors and it: too few agree to judge it
    assert not agent.all_landmarks_found()
    # without the option the weak one is fitted, and with three nothing can judge it: g moves metres
    loose = agent_with(None)
    assert set(loose.anchors) == set(loose.found) and loose.dropped == []
    assert np.linalg.norm(loose.alignment.apply(venue_xy["L2"])[0] - [20.0, 0.0]) > 3.0
    # L2 read weakly where the map puts it: three agree, which judges "L3" false
    read(agent, "L2", (20.0, 0.0), 0.52, 20.0)
    agent._align(pose, 20.0)
    assert agent.dropped == [(20.0, "shop3")] and set(agent.found) == {"L0", "L1", "L2"}
    assert set(agent.anchors) == {"L0", "L1"} and agent.next_id == "L3"  # L2 still tentative
    # a closer view scores L2's sign higher: now it anchors the map
    read(agent, "L2", (20.0, 0.0), 0.8, 30.0)
    agent._align(pose, 30.0)
    assert set(agent.anchors) == {"L0", "L1", "L2"} and agent.next_id == "L3"
    assert agent.alignment.apply(venue_xy["L3"])[0] == pytest.approx([30.0, 0.0], abs=1.0)  # where to look


def test_alignment_refuses_duplicate_landmarks_and_handles_collinear_ones():
    magsac = REG.build("aligner", "magsac")
    assert magsac.fit(np.array([[10.0, 10.0], [10.0, 10.0]]), np.array([[0.0, 0.0], [1.0, 1.0]])) is None
    assert magsac.fit(np.array([[10.0, 10.0]]), np.array([[0.0, 0.0]])) is None
    assert magsac.fit(np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([[3.0, 3.0], [3.0, 3.0]])) is None
    # collinear landmarks fix a similarity (unlike an affine map): it is recovered, not refused
    true = Similarity2D(2.0, 0.5, (1.0, 2.0))
    line = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    T = magsac.fit(line, true.apply(line))
    assert T.scale == pytest.approx(2.0, rel=1e-3) and T.theta == pytest.approx(0.5, abs=1e-3)


def test_image_maps_are_flipped_before_alignment():
    xy = venue_to_right_handed([[10.0, 20.0]], "image")
    assert xy.tolist() == [[10.0, -20.0]]
    assert venue_to_right_handed([[10.0, 20.0]], "metric").tolist() == [[10.0, 20.0]]


def test_utilities_match_the_papers_equations():
    planner = REG.build("planner", "signage-aware")  # Table I: eta 0.1, lambda 5, mu_gain 5, mu_radius 10, beta 9
    p = np.array([0.0, 0.0])
    g = np.array([10.0, 0.0])
    near_along = Frontier((4.0, 0.0), 50.0)  # toward the subgoal, 4 m: h = 1, mu = 5
    far_across = Frontier((0.0, 20.0), 50.0)  # perpendicular, 20 m: h = 0, mu = 1
    assert planner.frontier_utility(p, near_along, g) == pytest.approx(5 * 5 * 1.0 - 0.1 * 4)
    assert planner.frontier_utility(p, far_across, g) == pytest.approx(5 * 1 * 0.0 - 0.1 * 20)
    behind = Frontier((-6.0, 0.0), 50.0)  # h = -1
    assert planner.frontier_utility(p, behind, g) == pytest.approx(5 * 5 * -1.0 - 0.1 * 6)
    # before two landmarks: information gain in place of h, normalised to a 3 m disc
    assert planner.frontier_utility(p, Frontier((4.0, 0.0), 14.15), None) == pytest.approx(5 * 5 * 0.5 - 0.4, abs=1e-3)
    # Eq. 3 everywhere by default; with near_subgoal_m, information gain near the predicted landmark
    assert planner.frontier_utility(p, Frontier((-4.0, 0.0), 14.15), np.array([5.0, 0.0])) == pytest.approx(
        5 * 5 * -1.0 - 0.4
    )
    near = REG.build("planner", "signage-aware", near_subgoal_m=8.0)
    assert near.frontier_utility(p, Frontier((-4.0, 0.0), 14.15), np.array([5.0, 0.0])) == pytest.approx(
        5 * 5 * 0.5 - 0.4, abs=1e-3
    )
    v = Viewpoint(Pose2D(3.0, 4.0, 0.0), 0.8, 1)
    assert planner.viewpoint_utility(p, v) == pytest.approx(9 * 0.8 - 0.1 * 5)
    goal = planner.select(Pose2D(0, 0, 0), [near_along, far_across], [v], g)
    assert goal.kind == "frontier" and goal.xy == (4.0, 0.0)  # 24.6 > 6.7
    rrt = REG.build("planner", "rrt-exploration")
    assert rrt.select(Pose2D(0, 0, 0), [near_along, far_across], [v], g).kind == "frontier"
    nearest = REG.build("planner", "nearest-frontier").select(Pose2D(0, 0, 0), [far_across, near_along], [], None)
    assert nearest.xy == (4.0, 0.0)


def test_lambda_accepts_the_papers_name():
    p = REG.get("planner", "signage-aware").cls.Params(**{"lambda": 7.0})
    assert p.lambda_ == 7.0


@pytest.mark.parametrize("name", ["astar", "ompl-informed-rrtstar"])
def test_path_planners_find_a_path_and_report_none(name):
    g = room_grid()
    g.log_odds[:, 100:] = -2.0  # make the far side known free
    g.log_odds[:, -2:] = 3.0
    planner = REG.build("path_planner", name, allow_unknown=False)
    path = planner.plan(g, (3.0, 5.0), (15.0, 5.0), 0.3)
    assert path is not None and math.dist(path[0], (3, 5)) < 0.5 and math.dist(path[-1], (15, 5)) < 0.5
    ok = g.traversable(0.3)
    for a, b in zip(path, path[1:]):  # the whole path stays on traversable cells
        for s in np.linspace(0, 1, 50):
            cell = g.to_cell(np.array(a) + s * (np.array(b) - np.array(a)))[0]
            assert ok[cell[0], cell[1]]
    g.log_odds[30:70, 98:100] = 3.0  # close the doorway: no path
    assert planner.plan(g, (3.0, 5.0), (15.0, 5.0), 0.3) is None


def _corridor(width_m: float) -> OccupancyGrid:
    """A known corridor 40 m long and ``width_m`` wide (walls at y = 0 and y = width_m), along x."""
    g = OccupancyGrid.empty((0, -1, 40, width_m + 1), 0.1)
    g.log_odds[:] = -2.0
    rows = g.to_cell(np.array([[0.0, 0.0], [0.0, width_m]]))[:, 0]
    g.log_odds[: rows[0] + 1] = g.log_odds[rows[1] :] = 3.0
    return g


def test_astar_with_clearance_keeps_to_the_middle_of_a_corridor():
    g = _corridor(6.0)
    start, goal = (1.0, 0.6), (39.0, 0.6)  # both beside the wall at y = 0
    hugging = REG.build("path_planner", "astar", allow_unknown=False).plan(g, start, goal, 0.3)
    assert max(abs(y - 0.6) for _, y in hugging) < 0.2  # the shortest path runs along the wall
    centred = REG.build("path_planner", "astar", allow_unknown=False, clearance_m=2.5).plan(g, start, goal, 0.3)
    assert math.dist(centred[0], start) < 0.5 and math.dist(centred[-1], goal) < 0.5
    middle = [p for p in centred if 10 < p[0] < 30]
    assert middle and all(abs(y - 3.0) < 0.4 for _, y in middle), centred  # the simplified path stays centred
    ok = g.traversable(0.3)
    assert all(ok[tuple(g.to_cell(np.array([p]))[0])] for p in centred)
    # a passage narrower than the clearance is still taken, down its middle
    narrow = REG.build("path_planner", "astar", allow_unknown=False, clearance_m=2.5).plan(
        _corridor(1.2), (1.0, 0.6), (39.0, 0.6), 0.3
    )
    assert narrow is not None and all(abs(y - 0.6) < 0.15 for _, y in narrow)


# ---------------------------------------------------------------- episodes


def _episode_cfg(tmp_path, *overrides):
    from conftest import REPO

    from sigframe.config import load_config

    return load_config(REPO / "examples" / "explore-scene1.yaml", list(overrides))


def test_short_episode_end_to_end(tmp_path):
    from sigframe.harness.run import run_episode

    cfg = _episode_cfg(tmp_path, "run.max_sim_time_s=40")
    metrics = run_episode(cfg, tmp_path / "ep", show_progress=False)
    for key in (
        "signs_total",
        "signs_recognized",
        "false_recognitions",
        "coverage",
        "time_per_sign_s",
        "sim_time_s",
        "wall_time_s",
        "path_length_m",
        "stop_reason",
    ):
        assert key in metrics
    assert metrics["signs_total"] == 4 and metrics["stop_reason"] in ("time_limit", "all_landmarks", "explored")
    assert metrics["path_length_m"] > 3.0  # it moved
    assert (tmp_path / "ep" / "trajectory.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "ep" / "metrics.json").read_text())["sim_time_s"] == metrics["sim_time_s"]
    signage = json.loads((tmp_path / "ep" / "signage_map.json").read_text(encoding="utf-8"))
    assert len(signage["landmarks"]) == metrics["signs_recognized"] + metrics["false_recognitions"]
    assert (tmp_path / "ep" / "signage_map.png").exists()


def test_episode_with_sensor_dropouts_ends_with_a_stop_reason(tmp_path):
    from sigframe.harness.run import run_episode

    cfg = _episode_cfg(
        tmp_path,
        "run.max_sim_time_s=15",
        "environment.params.camera.dropout_rate=0.5",
        "environment.params.lidar.dropout_rate=0.5",
    )
    metrics = run_episode(cfg, tmp_path / "drop", show_progress=False)
    assert metrics["stop_reason"] == "time_limit" and metrics["sim_time_s"] >= 15


def test_frontiers_set_aside_do_not_end_the_episode_as_explored(monkeypatch):
    """A planner that finds no path sets every frontier aside for a while: that is not 'explored'."""
    from conftest import REPO

    from sigframe.config import load_config
    from sigframe.episode import Episode

    cfg = load_config(
        REPO / "examples" / "explore-scene1.yaml",
        ["run.max_sim_time_s=40", "run.stuck_limit=1000", "environment.params.world.pedestrians=0"],
    )
    episode = Episode(cfg)
    calls = []
    monkeypatch.setattr(episode.agent.parts.path_planner, "plan", lambda *a, **k: calls.append(a) or None)
    try:
        metrics = episode.run()
    finally:
        episode.close()
    assert len(calls) >= 5 and metrics["stop_reason"] == "time_limit"


def test_run_needs_every_stage(tmp_path, cli):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("route: {name: tsp}\n")
    from conftest import run_sigframe

    proc = run_sigframe("run", cfg, "--out", tmp_path / "o")
    assert proc.returncode == 2 and "`sigframe run` needs sections: environment, mapper" in proc.stderr


def test_episode_with_a_landmark_that_is_not_in_the_world_ends(tmp_path):
    """The venue map lists a shop that is not there (an unreachable landmark): no hang, a stop reason."""
    from conftest import REPO

    from sigframe.config import load_config
    from sigframe.harness.run import run_episode

    cfg = load_config(
        REPO / "examples" / "explore-scene1.yaml",
        [
            "environment.params.world={source: procedural, shops: 4, seed: 2, pedestrians: 0}",
            "environment.params.venue_map={source: generated, extra_labels: 1}",
            "run.max_sim_time_s=30",
        ],
    )
    metrics = run_episode(cfg, tmp_path / "extra", show_progress=False)
    assert metrics["signs_total"] == 4  # the extra label is no shop of this world
    assert metrics["stop_reason"] in ("time_limit", "explored", "all_landmarks", "stuck")


def test_icp_refinement_uses_unrecognised_signs():
    from sigframe_plugins.aligners import icp_refine

    rng = np.random.default_rng(1)
    true = Similarity2D(0.1, math.radians(10), (5.0, 3.0))
    venue = rng.uniform(0, 1000, (10, 2))
    # two recognised landmarks with 1.5 m of error each: a poor two-point fit
    map_xy = venue[:2]
    world = true.apply(map_xy) + np.array([[1.5, 0.0], [-1.5, 0.0]])
    T0 = Similarity2D.from_two(map_xy, world)
    observed = true.apply(venue) + rng.normal(0, 0.2, (10, 2))  # every sign seen, unrecognised
    T = icp_refine(T0, map_xy, world, venue, observed)
    err0 = np.linalg.norm(T0.apply(venue[2:]) - true.apply(venue[2:]), axis=1).mean()
    err = np.linalg.norm(T.apply(venue[2:]) - true.apply(venue[2:]), axis=1).mean()
    assert err < 0.5 * err0, (err, err0)
    assert REG.build("aligner", "magsac", icp=True).fit(map_xy, world, venue, observed).scale == pytest.approx(
        0.1, rel=0.02
    )


SWEEP_QUICK = ("--set", "run.max_sim_time_s=6", "--set", "environment.params.world.pedestrians=0")


def test_bench_explore_sweep_resumes_and_reports_crashes(tmp_path, cli):
    from conftest import REPO

    cfg = REPO / "examples" / "explore-scene1.yaml"
    args = [
        "bench",
        "explore",
        cfg,
        "--out",
        tmp_path / "sweep",
        "--starts",
        "2",
        "--trials",
        "1",
        "--method",
        "ours",
        "--method",
        "baseline: planner.name=rrt-exploration",
        *SWEEP_QUICK,
    ]
    res = cli(*args)
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "sweep" / "results.json").read_text())
    assert [(t["method"], t["start"], t["status"]) for t in doc["trials"]] == [
        ("ours", 0, "ok"),
        ("ours", 1, "ok"),
        ("baseline", 0, "ok"),
        ("baseline", 1, "ok"),
    ]
    resolved = (Path(doc["trials"][2]["out"]) / "config.resolved.yaml").read_text()
    assert "name: rrt-exploration" in resolved
    starts = {json.loads((Path(t["out"]) / "trajectory.json").read_text())["trajectory"][0][1] for t in doc["trials"]}
    assert len(starts) == 2  # two different start points
    oracle = doc["trials"][0]["oracle"]
    assert len(oracle["order"]) == doc["trials"][0]["metrics"]["signs_total"] == 4 and not oracle["unreachable"]
    assert oracle["time_s"] == pytest.approx(oracle["length_m"] / 0.8)
    assert doc["trials"][2]["oracle"] == oracle  # same venue, start and seed: computed once, shared
    assert len(list((tmp_path / "sweep" / "oracles").glob("*.json"))) == 2
    table = (tmp_path / "sweep" / "table.md").read_text()
    assert "explore-scene1 start 1: coverage" in table and "| baseline |" in table and "| oracle tour |" in table
    assert (tmp_path / "sweep" / "progress.png").exists() and (tmp_path / "sweep" / "trajectories.png").exists()
    # rerun: finished trials are not run again
    res = cli(*args)
    doc = json.loads((tmp_path / "sweep" / "results.json").read_text())
    assert [t["status"] for t in doc["trials"]] == ["cached"] * 4
    assert "| ours | " in table.split("False recognitions per episode")[1]
    cells = (tmp_path / "sweep" / "cells.md").read_text()
    assert "| explore-scene1 | 1 | baseline | 1 |" in cells
    # a report of what is measured of a bigger sweep runs nothing and says how much that is
    more = [a if a != "1" else "3" for a in args]  # 3 trials per start point
    res = cli(*more, "--measured-only", "--report", tmp_path / "partial")
    assert res.exit_code == 0, res.output
    assert "Measured: 4 of the 12 planned trials" in (tmp_path / "partial" / "table.md").read_text()
    assert not (tmp_path / "sweep" / "trials" / "ours" / "explore-scene1" / "start0" / "seed2").exists()
    # a trial that crashes is reported and does not stop the sweep
    res = cli(
        "bench",
        "explore",
        cfg,
        "--out",
        tmp_path / "sweep2",
        "--starts",
        "1",
        "--trials",
        "2",
        "--set",
        "run.max_sim_time_s=5",
        "--set",
        "environment.params.world.source=osm",
    )
    assert res.exit_code == 0
    doc = json.loads((tmp_path / "sweep2" / "results.json").read_text())
    assert [t["status"] for t in doc["trials"]] == ["error", "error"]
    assert "osm_path" in doc["trials"][0]["error"]
    assert "2 trial(s) failed" in (tmp_path / "sweep2" / "table.md").read_text()


def test_bench_explore_method_errors(tmp_path, cli):
    from conftest import REPO

    cfg = REPO / "examples" / "explore-scene1.yaml"
    res = cli("bench", "explore", cfg, "--out", tmp_path / "o", "--method", "b: planner.nme=x")
    assert res.exit_code == 2 and "planner.nme" in res.output
    res = cli("bench", "explore", cfg, "--out", tmp_path / "o", "--method", "b: planner.name")
    assert res.exit_code == 2 and "overrides must be KEY=VALUE" in res.output
    res = cli("bench", "explore", cfg, "--out", tmp_path / "o", "--method", "a:", "--method", "a:")
    assert res.exit_code == 2 and "method labels must be distinct" in res.output
    # a misspelt preset is an error, not the configs as they are under its name
    res = cli("bench", "explore", cfg, "--out", tmp_path / "o", "--method", "ours-open-wrld")
    assert res.exit_code == 2 and "no such preset (did you mean ours-open-world" in res.output
    assert not (tmp_path / "o").exists()


def test_run_takes_a_method_and_set_overrides_it(tmp_path, cli):
    from conftest import REPO

    res = cli(
        "run",
        REPO / "examples" / "explore-scene1.yaml",
        "--method",
        "ours-open-world-whole",
        "--set",
        "recognizer.params.surplus_max=0.3",
        "--set",
        "run.max_sim_time_s=2",
        "--quiet",
        "--out",
        tmp_path / "ep",
    )
    assert res.exit_code == 0, res.output
    resolved = yaml.safe_load((tmp_path / "ep" / "config.resolved.yaml").read_text())
    assert resolved["aligner"]["name"] == "kalman"  # from the preset's chain (ours-open-world)
    assert resolved["run"]["wall_views"]["max_walls"] == 2  # -rectified
    assert resolved["recognizer"]["params"]["surplus_max"] == 0.3  # --set after the preset's 0.2
    res = cli("run", REPO / "examples" / "explore-scene1.yaml", "--method", "rrt", "--out", tmp_path / "ep2")
    assert res.exit_code == 2 and "did you mean rrt-exploration" in res.output


def test_the_suite_summary_compares_each_method_with_rrt_exploration_cell_by_cell(tmp_path):
    from sigframe.harness.explore import write_report

    def trial(method, venue, seed, found, per_sign, false, goals=()):
        out = tmp_path / "trials" / method / venue / f"seed{seed}"
        out.mkdir(parents=True)
        (out / "trajectory.json").write_text(json.dumps({"goals": [[0.0, kind, 0.0, 0.0] for kind in goals]}))
        metrics = {
            "signs_recognized": found,
            "signs_total": 9,
            "time_per_sign_s": per_sign,
            "false_recognitions": false,
            "first_recognition_s": {f"s{k}": 10.0 * (k + 1) for k in range(found)},
            "stop_reason": "time_limit",
            "sim_time_s": 900.0,
        }
        oracle = {"time_s": 45.0}
        return {"method": method, "venue": venue, "start": 0, "seed": seed, "out": str(out), "status": "ok",
                "metrics": metrics, "oracle": oracle}  # fmt: skip

    results = [
        trial("ours", "a", 0, 9, 50.0, 0, ("frontier", "viewpoint", "frontier", "frontier")),
        trial("ours", "b", 0, 8, 60.0, 1),
        trial("rrt-exploration", "a", 0, 6, 100.0, 2, ("frontier",)),
        trial("rrt-exploration", "b", 0, 3, 120.0, 2),
    ]
    write_report(results, tmp_path / "report")
    table = (tmp_path / "report" / "table.md").read_text()
    rows = {line.split(" | ")[0]: line for line in table.splitlines() if "Over the whole" in table and "%" in line}
    ours = rows["| ours"].split(" | ")
    assert ours[1:] == ["2", "94.44 +/- 7.86%", "0.50 +/- 0.71", "0.50 +/- 0.00 (2)", "2.00 +/- 0.00 (1)", "25.0% |"]
    assert rows["| rrt-exploration"].split(" | ")[4:6] == ["1.00 +/- 0.00 (2)", "- (0)"]
    # cell by cell, under the floor: the oracle tour's 45 s over 9 landmarks, over rrt's 100 s and 120 s a sign
    ratios = table.split("Time per sign as a ratio to rrt-exploration's in the same cell")[1].splitlines()
    assert "| floor | 0.05 | 0.04 |" in ratios and "| ours | 0.50 | 0.50 |" in ratios


def test_ray_executor_gives_the_local_results(tmp_path):
    """The Ray path (a local Ray instance: Ray 2.60 has no local_mode) matches local processes trial for trial."""
    pytest.importorskip("ray")
    from conftest import REPO

    from sigframe.harness.explore import Method, plan_trials, run_sweep

    cfg = REPO / "examples" / "explore-scene1.yaml"
    quick = ("run.max_sim_time_s=8", "environment.params.world.pedestrians=2")
    methods = [Method("ours")]
    local = run_sweep(plan_trials([cfg], methods, 1, 2, tmp_path / "local", quick), workers=1)
    ray_results = run_sweep(plan_trials([cfg], methods, 1, 2, tmp_path / "ray", quick), executor="ray")
    assert [r["status"] for r in ray_results] == ["ok", "ok"]
    drop = ("wall_time_s", "realtime_factor", "replan_ms_median", "perception_ms_median")
    for a, b in zip(local, ray_results):
        assert (a["seed"], a["start"]) == (b["seed"], b["start"])
        assert {k: v for k, v in a["metrics"].items() if k not in drop} == {
            k: v for k, v in b["metrics"].items() if k not in drop
        }
        assert a["oracle"] == b["oracle"]


def _two_shop_truth():
    from sigframe.truth import ShopTruth, SignTruth, WorldTruth

    def rect(x0, y0, x1, y1):
        return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))

    shops = (
        ShopTruth("a", "Alpha", rect(12, 3, 18, 7), ((12, 3), (18, 3)), ("sa",)),
        ShopTruth("b", "Beta", rect(25, 3, 28, 7), ((25, 3), (25, 7)), ("sb",)),
        ShopTruth("c", "Gamma", rect(5, 6, 8, 10), ((5, 6), (8, 6)), ("sc",)),
    )
    signs = (
        SignTruth("sa", "Alpha", "a", True, (15, 3, 2.5), (0, -1), 2, 0.5, ""),
        SignTruth("sb", "Beta", "b", True, (25, 5, 2.5), (-1, 0), 2, 0.5, ""),
        # faces the outer wall 0.2 m away: no viewpoint can be reached
        SignTruth("sc", "Gamma", "c", True, (6.5, 9.8, 2.5), (0, 1), 2, 0.5, ""),
    )
    return WorldTruth("two-shops", (rect(0, -5, 30, 10),), (), (), shops, signs)


def test_misses_are_told_apart_by_how_the_robot_saw_their_signs(tmp_path, cli):
    from sigframe.harness.misses import CameraModel, LineOfSight, missed_landmarks

    truth = _two_shop_truth()
    sight = LineOfSight(truth)
    assert sight.clear((10.0, 0.0), (20.0, 0.0)) and not sight.clear((10.0, 5.0), (20.0, 5.0))  # shop a between
    poses = np.array(
        [
            [0.0, 15.0, 0.0, math.pi / 2],  # 3 m in front of Alpha's sign, facing it
            [1.0, 20.0, -3.0, math.atan2(8.0, 5.0)],  # Beta's sign 9.4 m away, 58 deg off its normal
            [2.0, 20.0, -3.0, -math.pi / 2],  # the same spot facing away: nothing in view
        ]
    )
    camera = CameraModel(70.0, 55.0, 0.0, 1.2)
    misses = {m.name: m for m in missed_landmarks(truth, {"Alpha", "Beta", "Gamma"}, set(), poses, camera)}
    assert misses["Alpha"].kind == "seen_well" and misses["Alpha"].best_view_m == pytest.approx(3.0, abs=0.01)
    assert misses["Beta"].kind == "far_or_askew" and misses["Beta"].best_view_angle_deg == pytest.approx(58.0, abs=0.1)
    assert misses["Gamma"].kind == "never_in_view" and misses["Gamma"].views == 0
    assert [m.name for m in missed_landmarks(truth, {"Alpha", "Beta"}, {"Alpha"}, poses, camera)] == ["Beta"]
    under = np.array([[0.0, 15.0, 2.2, math.pi / 2]])  # 0.8 m in front: the sign 1.3 m up is above the frame
    assert missed_landmarks(truth, {"Alpha"}, set(), under, camera)[0].kind == "never_in_view"
    tilted = CameraModel(70.0, 55.0, 0.0, 1.2, pitch_deg=40.0)  # looking up: the sign overhead is in the frame
    assert missed_landmarks(truth, {"Alpha"}, set(), under, tilted)[0].kind == "seen_well"
    res = cli("bench", "misses", tmp_path, "--out", tmp_path / "m")
    assert res.exit_code == 2 and "no finished trial" in res.output


def test_oracle_tour_on_a_known_floor_plan():
    from sigframe.errors import InputError
    from sigframe.harness.oracle import oracle_tour
    from sigframe.types import Pose2D

    truth = _two_shop_truth()
    tour = oracle_tour(truth, Pose2D(2.0, 0.0, 0.0), {"Alpha", "Beta", "Gamma"}, speed_mps=0.8, view_distance_m=3.0)
    assert tour.order == ("Alpha", "Beta") and tour.unreachable == ("Gamma",)
    assert tour.viewpoints["Alpha"] == pytest.approx((15.0, 0.0), abs=0.15)
    assert tour.viewpoints["Beta"] == pytest.approx((22.0, 5.0), abs=0.15)
    expected = 13.0 + math.hypot(7.0, 5.0)
    assert tour.length_m == pytest.approx(expected, rel=0.05)
    assert tour.time_s == pytest.approx(tour.length_m / 0.8)
    with pytest.raises(InputError, match="not in the free space"):
        oracle_tour(truth, Pose2D(15.0, 5.0, 0.0), {"Alpha"})  # inside shop Alpha
    with pytest.raises(InputError, match="speed must be positive"):
        oracle_tour(truth, Pose2D(2.0, 0.0, 0.0), {"Alpha"}, speed_mps=0)


def test_rerun_recording_of_an_episode(tmp_path, cli):
    rrchunk = pytest.importorskip("rerun.chunk")
    from conftest import REPO

    rrd = tmp_path / "ep.rrd"
    res = cli(
        "run",
        REPO / "examples" / "explore-scene1.yaml",
        "--out",
        tmp_path / "ep",
        "--quiet",
        "--set",
        "run.max_sim_time_s=6",
        "--rerun",
        rrd,
    )
    assert res.exit_code == 0, res.output
    paths = {str(chunk.entity_path) for chunk in rrchunk.RrdReader(rrd).stream()}
    for entity in (
        "/camera/rgb",
        "/camera/depth",
        "/map/occupancy",
        "/map/lidar",
        "/map/frontiers",
        "/map/trajectory/0",
        "/map/path",
    ):
        assert entity in paths, (entity, sorted(paths))
    res = cli(
        "run", REPO / "examples" / "explore-scene1.yaml", "--out", tmp_path / "ep2", "--rerun", tmp_path / "x.txt"
    )
    assert res.exit_code == 2 and "must end in .rrd" in res.output


def _bare_agent(venue, route, venue_xy, **run):
    """A SignageAgent with only what its candidate and subgoal logic reads (no components built)."""
    from types import SimpleNamespace

    from sigframe.agent import SignageAgent
    from sigframe.config import ControlSection, RunSection

    agent = SignageAgent.__new__(SignageAgent)
    agent.run, agent.control = RunSection(seed=0, max_sim_time_s=10, **run), ControlSection()
    agent.parts = SimpleNamespace(recognizer=SimpleNamespace(params=SimpleNamespace(h=1)))
    agent.venue, agent.route, agent.venue_xy = venue, route, venue_xy
    agent.alignment, agent.last_id, agent.found, agent.subgoals = None, None, {}, []
    agent._passed, agent._near_since, agent.retired, agent._look_radius = {}, {}, [], {}
    agent._suspects, agent.restored, agent._facades = {}, [], (-math.inf, [])
    agent._search = (-math.inf, None, None)
    agent.coverage = CameraCoverage(agent.control.read_range_m)
    agent.goals = SimpleNamespace(visited=set(), frontiers_detected=-1, frontiers=[])
    agent.place_viewpoint_id = {lm.id: -1 - k for k, lm in enumerate(venue.landmarks)}
    agent.subgoal, agent.next_id = None, None
    agent.timed_out, agent._g_since, agent._route_pick, agent._spared = [], None, None, set()
    agent.goals.goal = None
    agent.robot = SimpleNamespace(v_max=0.8)
    return agent


def _line_venue():
    from sigframe.venue.model import Landmark, VenueMap
    from sigframe.venue.topology import build_topological_graph, plan_route

    venue = VenueMap(tuple(Landmark(f"L{i}", f"shop{i}", (100.0 * i, 0.0)) for i in range(5)), "metric", "test")
    route = plan_route(build_topological_graph(venue, 150.0), start="L0")
    return venue, route, {lm.id: np.array(lm.position) for lm in venue.landmarks}


def test_candidates_add_what_the_aligned_map_puts_near_the_sign():
    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, candidate_radius_m=15.0)
    agent.last_id = "L0"
    # before any alignment: Eq. 1's h-hop neighbours only
    assert agent._candidates(np.array([40.0, 0.0, 2.0])) == {"shop0", "shop1"}
    agent.alignment = Similarity2D(0.1, 0.0, (0.0, 0.0))  # 100 map units = 10 m
    # shop3 and shop4 are predicted 8.5 m and 3.6 m from the sign, shop2 18 m
    assert agent._candidates(np.array([38.0, 3.0, 2.0])) == {"shop0", "shop1", "shop3", "shop4"}
    h_hop_only = _bare_agent(venue, route, venue_xy, candidate_radius_m=None)
    h_hop_only.last_id, h_hop_only.alignment = "L0", agent.alignment
    assert h_hop_only._candidates(np.array([38.0, 3.0, 2.0])) == {"shop0", "shop1"}
    agent.last_id = None
    assert agent._candidates(np.array([38.0, 3.0, 2.0])) is None  # all names


def test_the_landmark_steered_to_is_a_candidate_where_its_places_uncertainty_reaches_the_sign():
    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, candidate_radius_m=15.0, subgoal_candidate_sigmas=2.0)
    agent.last_id, agent.found = "L0", {"L0": np.zeros(2), "L1": np.array([10.0, 0.0])}
    # shop3, predicted at (30, 0), 12 m std: no h-hop neighbour of L0 and 22 m from the sign at (30, 22)
    agent.alignment = Similarity2D(0.1, 0.0, (0.0, 0.0), covariance=np.diag([0.0, 0.0, 144.0, 144.0]))
    sign = np.array([30.0, 22.0, 2.0])
    assert agent._candidates(sign) == {"shop0", "shop1"}  # no g yet
    agent.next_id = "L3"
    assert agent._candidates(sign) == {"shop0", "shop1", "shop3"}  # within 2 std of g's place
    assert agent._candidates(np.array([30.0, 30.0, 2.0])) == {"shop0", "shop1"}  # 30 m: beyond 2 std
    agent.alignment = Similarity2D(0.1, 0.0, (0.0, 0.0), covariance=np.diag([0.0, 0.0, 4.0, 4.0]))
    # a tight place (2 m std): candidate_radius_m is the least reach
    assert agent._candidates(np.array([30.0, 14.0, 2.0])) == {"shop0", "shop1", "shop3"}
    assert agent._candidates(sign) == {"shop0", "shop1"}
    off = _bare_agent(venue, route, venue_xy, candidate_radius_m=15.0)
    off.last_id, off.found, off.next_id, off.alignment = "L0", agent.found, "L3", agent.alignment
    assert off._candidates(np.array([30.0, 16.0, 2.0])) == {"shop0", "shop1"}  # the paper's candidates


def _subgoal(agent, last_id, found, T, pose, t):
    agent.last_id, agent.found = last_id, dict.fromkeys(found)
    return agent._subgoal(T, pose, t)


def test_an_unrecognisable_next_landmark_is_passed_over_then_revisited():
    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, subgoal_patience_s=30.0, subgoal_max_std_m=None)
    T = Similarity2D(0.1, 0.0, (0.0, 0.0))
    found = {"L0", "L1"}
    at_l2 = Pose2D(20.0, 1.0, 0.0)
    assert _subgoal(agent, "L1", found, T, at_l2, 100.0) == pytest.approx([20.0, 0.0])
    assert _subgoal(agent, "L1", found, T, at_l2, 125.0) == pytest.approx([20.0, 0.0])
    # 31 s near where L2 should be, not recognised: on to L3
    assert _subgoal(agent, "L1", found, T, at_l2, 131.0) == pytest.approx([20.0, 0.0])
    assert _subgoal(agent, "L1", found, T, at_l2, 132.0) == pytest.approx([30.0, 0.0])
    # once the rest of the route is found, L2 comes back
    assert _subgoal(agent, "L4", {"L0", "L1", "L3", "L4"}, T, at_l2, 200.0) == pytest.approx([20.0, 0.0])
    assert [s[1] for s in agent.subgoals] == ["L2", "L3", "L2"]


def test_a_next_landmark_that_holds_the_pull_too_long_is_passed_over_and_comes_back_when_the_rest_are_done():
    """Grand'Place k9 (ours-open-world-onward, start 1, seed 0): g was the library, whose sign the mall barely
    shows, from 414 s to 1498 s; the robot never stood near its place for the patience, and the loose
    alignment never let its seen place retire it. With run.subgoal_budget_factor it is passed over once it has
    pulled the robot that many times the drive to it (at least control.subgoal_budget_min_s)."""
    venue, route, venue_xy = _line_venue()  # L2 predicted at (20, 0) under T
    T, far = Similarity2D(0.1, 0.0, (0.0, 0.0)), Pose2D(-60.0, 0.0, 0.0)  # 80 m away: 100 s at 0.8 m/s
    for budget in (None, 3.0):
        agent = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None, subgoal_budget_factor=budget)
        held = [_subgoal(agent, "L1", {"L0", "L1"}, T, far, t) for t in (100.0, 250.0, 399.0)]
        assert all(g == pytest.approx([20.0, 0.0]) for g in held)  # 3 x 100 s: not yet
        later = _subgoal(agent, "L1", {"L0", "L1"}, T, far, 401.0)
        if budget is None:  # the paper: g holds, however long it takes
            assert later == pytest.approx([20.0, 0.0]) and agent.timed_out == []
            continue
        assert agent.timed_out == [(401.0, "shop2")]
        assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 402.0) == pytest.approx([30.0, 0.0])  # on to L3
        assert agent._g_since[0] == "L3" and agent._g_since[1] == 402.0  # its own time starts
        # L3 and L4 found: the route has nothing else left, L2 comes back with its time started again
        assert _subgoal(agent, "L4", {"L0", "L1", "L3", "L4"}, T, far, 500.0) == pytest.approx([20.0, 0.0])
        assert agent._g_since == ("L2", 500.0, pytest.approx(80.0))
    near = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None, subgoal_budget_factor=3.0)
    close = Pose2D(16.0, 0.0, 0.0)  # 4 m away: the budget's floor, 120 s, applies
    assert _subgoal(near, "L1", {"L0", "L1"}, T, close, 100.0) == pytest.approx([20.0, 0.0])
    assert _subgoal(near, "L1", {"L0", "L1"}, T, close, 219.0) == pytest.approx([20.0, 0.0])
    _subgoal(near, "L1", {"L0", "L1"}, T, close, 221.0)
    assert near.timed_out == [(221.0, "shop2")]
    assert _subgoal(near, "L1", {"L0", "L1"}, T, close, 222.0) == pytest.approx([30.0, 0.0])


def test_a_next_landmarks_time_is_held_while_the_robot_drives_to_look_at_its_walls_up_to_twice_that_time():
    """procedural-b (ours-open-world-sought, start 0, seed 1): 潮梨仔 was passed over on time with the robot 10 m
    from the viewpoint facing its sign's facade. With control.subgoal_budget_spares_approach its time does not
    run out while the robot's goal is a viewpoint on g's walls, up to twice that time; a frontier near g or a
    viewpoint elsewhere do not hold it."""
    from sigframe.types import Goal

    venue, route, venue_xy = _line_venue()  # L2 predicted at (20, 0) under T
    T, far = Similarity2D(0.1, 0.0, (0.0, 0.0)), Pose2D(-60.0, 0.0, 0.0)  # 80 m away: 300 s of budget
    passed_at = {}
    goals = {
        "g's wall": Goal((17.0, 0.0), 0.0, "viewpoint", 1.0, -7),
        "elsewhere": Goal((60.0, 0.0), 0.0, "viewpoint", 1.0, 12),
        "frontier": Goal((17.0, 0.0), None, "frontier", 1.0),
    }
    for spares in (False, True):
        for what, goal in goals.items():
            agent = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None, subgoal_budget_factor=3.0)
            agent.control = agent.control.model_copy(update={"subgoal_budget_spares_approach": spares})
            agent.goals.goal = goal
            t = 100.0
            while not agent.timed_out:
                assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, t) is not None
                t += 1.0
            passed_at[spares, what] = agent.timed_out[0][0]
    assert passed_at == {
        (False, "g's wall"): 401.0,
        (False, "elsewhere"): 401.0,
        (False, "frontier"): 401.0,
        (True, "g's wall"): 701.0,  # held, but not past twice its 300 s
        (True, "elsewhere"): 401.0,
        (True, "frontier"): 401.0,
    }


def test_a_loosely_placed_next_landmark_is_given_the_time_to_search_where_it_may_be():
    """Grand'Place k15 (ours-open-world-confirm, start 0, seed 0): the library's place lay 19 m from its sign
    (std 13.7 m), inside its block; its 146 s went on the nearest facade and the corridor beside it, and it was
    passed over before the robot got round to the side its sign faces. With
    run.subgoal_budget_search_sigmas the drive its time is counted from reaches that many of its standard
    deviations beyond g."""
    venue, route, venue_xy = _line_venue()  # L2 predicted at (20, 0) under T
    T, far = Similarity2D(0.1, 0.0, (0.0, 0.0)), Pose2D(-60.0, 0.0, 0.0)  # 80 m away: 100 s at 0.8 m/s
    passed_at = {}
    for sigmas in (None, 2.0):
        agent = _bare_agent(
            venue,
            route,
            venue_xy,
            subgoal_patience_s=None,
            subgoal_budget_factor=3.0,
            subgoal_budget_search_sigmas=sigmas,
        )
        t = 100.0
        while not agent.timed_out:
            assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, t) is not None
            t += 1.0
        passed_at[sigmas] = agent.timed_out[0][0]
        std = agent.subgoal_std  # two anchors 10 m apart, g 10 m beyond them: loosely placed
    assert std > 3.0
    assert passed_at[None] == 401.0  # 3 x 100 s after it became g
    assert passed_at[2.0] == pytest.approx(100.0 + 3.0 * (80.0 + 2.0 * std) / 0.8, abs=1.0)


def test_reading_a_found_landmark_again_swings_g_back_unless_the_route_goes_on_from_the_last_found():
    venue, route, venue_xy = _line_venue()
    T, pose = Similarity2D(0.1, 0.0, (0.0, 0.0)), Pose2D(15.0, 0.0, 0.0)
    goes_to = {}
    for route_from in ("last_recognised", "last_found"):
        agent = _bare_agent(
            venue, route, venue_xy, route_from=route_from, subgoal_patience_s=None, subgoal_max_std_m=None
        )
        agent.found = {"L0": np.array([0.0, 0.0]), "L2": np.array([20.0, 0.0])}  # found in this order
        agent.last_id = "L0"  # then L0's sign was read again
        goes_to[route_from] = agent._subgoal(T, pose, 100.0)
        assert agent.last_id == "L0"  # Eq. 1's tau_{t-1} either way
    assert goes_to["last_recognised"] == pytest.approx([10.0, 0.0])  # L1, back along the route (the paper)
    assert goes_to["last_found"] == pytest.approx([30.0, 0.0])  # L3, on from L2


def test_a_route_from_the_robot_goes_on_from_where_it_searched_for_a_landmark_it_passed_over():
    """Grand'Place k15 (ours-open-world-sought): a landmark passed over on time far from the last one found
    sent the robot back along the route from that one; with run.route_from 'robot' the route goes on from
    where the robot is."""
    venue, route, venue_xy = _line_venue()  # under T the landmarks lie at x = 0, 10, 20, 30, 40 m
    T, beyond_l3 = Similarity2D(0.1, 0.0, (0.0, 0.0)), Pose2D(45.0, 0.0, 0.0)
    goes_to = {}
    for route_from in ("last_found", "robot"):
        agent = _bare_agent(
            venue, route, venue_xy, route_from=route_from, subgoal_patience_s=None, subgoal_max_std_m=None
        )
        agent._passed = {"L2": None}  # L0 and L1 found, L2 passed over; the robot searched on past L3
        goes_to[route_from] = _subgoal(agent, "L1", {"L0", "L1"}, T, beyond_l3, 100.0)
    assert goes_to["last_found"] == pytest.approx([30.0, 0.0])  # L3, next after L1 on the route
    assert goes_to["robot"] == pytest.approx([40.0, 0.0])  # L4 then L3 (5 + 10 m) beats L3 then L4 (15 + 10 m)
    # the pick holds while the robot moves and the landmarks left stay the same ...
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, Pose2D(31.0, 0.0, 0.0), 101.0) == pytest.approx([40.0, 0.0])
    # ... and is made again from where the robot is once one is found: L4 found, L3 left, then L2 back
    assert _subgoal(agent, "L4", {"L0", "L1", "L4"}, T, Pose2D(41.0, 0.0, 0.0), 150.0) == pytest.approx([30.0, 0.0])
    assert _subgoal(agent, "L3", {"L0", "L1", "L3", "L4"}, T, Pose2D(31.0, 0.0, 0.0), 200.0) == pytest.approx(
        [20.0, 0.0]
    )


def _corridor_grid() -> OccupancyGrid:
    """A mapped corridor along x from 0 to 50 m, 6 m wide (walls at y = -3 and 3), unknown beyond its walls."""
    g = OccupancyGrid.empty((-5, -10, 55, 10), 0.1)
    g.log_odds[70:131, 50:551] = -2.0  # free, y -3..3, x 0..50
    g.log_odds[69:71, 50:551] = g.log_odds[130:132, 50:551] = 3.0
    return g


def _camera_at(x: float, y: float, yaw: float) -> np.ndarray:
    """world_T_camera of a camera 1.2 m up looking along ``yaw`` (optical axis: camera z)."""
    T = np.eye(4)
    T[:3, 0] = (math.sin(yaw), -math.cos(yaw), 0.0)
    T[:3, 1] = (0.0, 0.0, -1.0)
    T[:3, 2] = (math.cos(yaw), math.sin(yaw), 0.0)
    T[:3, 3] = (x, y, 1.2)
    return T


def test_the_camera_coverage_counts_walls_in_view_within_reading_range():
    from sigframe.types import CameraIntrinsics

    grid, K = _corridor_grid(), CameraIntrinsics.from_hfov(640, 480, 70)
    cov = CameraCoverage(read_range_m=8.0)
    cov.observe(grid, _camera_at(20.0, 0.0, math.pi / 2), K)  # facing the wall at y = 3 from 3 m
    walls, share = cov.seen_share(grid, (20.0, 3.0), 2.0)
    assert walls > 30 and share > 0.9
    assert cov.seen_share(grid, (20.0, -3.0), 2.0)[1] == 0.0  # the wall behind the camera
    assert cov.seen_share(grid, (40.0, 3.0), 2.0)[1] == 0.0  # beyond its field of view
    far = CameraCoverage(read_range_m=2.0)
    far.observe(grid, _camera_at(20.0, 0.0, math.pi / 2), K)
    assert len(far) == 0 and far.seen_share(grid, (20.0, 3.0), 2.0) == (walls, 0.0)  # out of reading range
    assert cov.seen_share(grid, (20.0, 8.0), 1.0) == (0, 0.0)  # no wall mapped there


def test_with_an_incidence_limit_walls_passed_edge_on_are_not_seen_and_get_facade_viewpoints():
    from sigframe.agent.viewpoints import facade_viewpoint_id, facade_viewpoints
    from sigframe.types import CameraIntrinsics

    grid, K = _corridor_grid(), CameraIntrinsics.from_hfov(640, 480, 70)
    any_angle, head_on = CameraCoverage(8.0), CameraCoverage(8.0, max_incidence_deg=50.0)
    for x in np.arange(2.0, 30.0, 1.0):  # driving down the corridor, camera ahead: side walls 55 deg off or more
        for cov in (any_angle, head_on):
            cov.observe(grid, _camera_at(x, 0.0, 0.0), K)
    assert any_angle.seen_share(grid, (20.0, 3.0), 2.0)[1] > 0.9
    assert head_on.seen_share(grid, (20.0, 3.0), 2.0)[1] == 0.0
    head_on.observe(grid, _camera_at(20.0, 0.0, math.pi / 2), K)  # turned to face the wall at y = 3
    assert head_on.seen_share(grid, (20.0, 3.0), 1.5)[1] > 0.9
    assert head_on.seen_share(grid, (20.0, -3.0), 1.5)[1] == 0.0

    unseen = head_on.unseen_frontage(grid)
    ys = grid.to_world(unseen)[:, 1]
    assert len(unseen) and set(np.round(np.abs(ys))) == {3.0}  # the corridor's two walls, not the far side of them
    at_20 = np.abs(grid.to_world(unseen)[:, 0] - 20.0) < 1.0
    assert not np.any(at_20 & (ys > 0))  # looked at head-on
    poses = facade_viewpoints(grid, unseen, distance_m=3.0)
    assert len({vid for vid, _ in poses}) == len(poses) > 20 and all(vid < 0 for vid, _ in poses)
    for _, pose in poses:  # in the corridor's middle, facing one wall or the other
        assert abs(pose.y) < 0.5 and abs(math.cos(pose.yaw)) < 0.1
    again = dict(facade_viewpoints(grid, head_on.unseen_frontage(grid), distance_m=3.0))
    assert again.keys() == dict(poses).keys() and facade_viewpoint_id((3, -2)) != facade_viewpoint_id((-2, 3))


def test_facade_viewpoints_are_offered_near_g_and_once_no_frontier_is_left():
    from types import SimpleNamespace

    from sigframe.types import CameraIntrinsics

    venue, route, venue_xy = _line_venue()
    grid, K = _corridor_grid(), CameraIntrinsics.from_hfov(640, 480, 70)
    agent = _bare_agent(venue, route, venue_xy, subgoal_facade_score=0.4, facade_viewpoint_score=0.2)
    agent.control = agent.control.model_copy(update={"read_max_incidence_deg": 50.0})
    agent.coverage = CameraCoverage(8.0, max_incidence_deg=50.0)
    agent.parts.mapper = SimpleNamespace(grid=grid)
    agent.coverage.observe(grid, _camera_at(2.0, 0.0, 0.0), K)
    assert agent._facade_viewpoints(0.0) == []  # frontiers left and no g
    agent.subgoal = np.array([20.0, 6.0])  # behind the wall at y = 3
    near = agent._facade_viewpoints(10.0)
    assert near and all(v.score == 0.4 and abs(v.pose.x - 20.0) < 5.0 and math.sin(v.pose.yaw) > 0.9 for v in near)
    assert agent._facade_viewpoints(11.0) == near  # made again only each replanning period
    agent.goals.visited.add(near[0].instance_id)
    assert near[0] not in agent._facade_viewpoints(11.5)
    agent.goals.frontiers_detected = 0  # explored: the whole corridor's walls, both sides
    everywhere = agent._facade_viewpoints(20.0)
    assert len(everywhere) > 20 and {v.score for v in everywhere} == {0.2, 0.4}
    assert {math.copysign(1, math.sin(v.pose.yaw)) for v in everywhere} == {-1.0, 1.0}
    # aligned, one landmark left to find: the walls near its predicted place come first
    aligned = _bare_agent(venue, route, venue_xy, facade_viewpoint_score=0.2)
    aligned.coverage, aligned.parts.mapper = agent.coverage, agent.parts.mapper
    aligned.alignment = Similarity2D(0.1, 0.0, (0.0, 6.0))  # L2 at (20, 6), behind the wall at y = 3
    aligned.found = {lid: np.array([10.0 * k, 3.0]) for k, lid in enumerate(venue_xy) if lid != "L2"}
    aligned.goals.frontiers_detected = 0
    ranked = sorted(aligned._facade_viewpoints(0.0), key=lambda v: -v.score)
    assert abs(ranked[0].pose.x - 20.0) < 3.0 and ranked[0].score > 0.35 and ranked[-1].score == pytest.approx(0.2)
    off = _bare_agent(venue, route, venue_xy)
    off.parts.mapper, off.subgoal = agent.parts.mapper, agent.subgoal
    off.goals.frontiers_detected = 0
    assert off._facade_viewpoints(0.0) == [] and not off._reads_coverage


def test_the_next_landmark_is_retired_once_its_place_is_seen_without_it_and_comes_back_when_mispredicted():
    from types import SimpleNamespace

    from sigframe.types import CameraIntrinsics

    venue, route, venue_xy = _line_venue()  # L2 predicted at (20, 0) under T
    agent = _bare_agent(venue, route, venue_xy, subgoal_retire_seen=0.6, subgoal_patience_s=None)
    grid, K = _corridor_grid(), CameraIntrinsics.from_hfov(640, 480, 70)
    agent.parts.mapper = SimpleNamespace(grid=grid)
    T = Similarity2D(0.1, 0.0, (0.0, 0.0))
    far = Pose2D(2.0, 0.0, 0.0)
    for t in (10.0, 500.0):  # not looked at yet: g stays, however long it takes
        assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, t) == pytest.approx([20.0, 0.0])
    for yaw in np.linspace(0, 2 * math.pi, 8, endpoint=False):  # the robot turns about at (18, 0)
        agent.coverage.observe(grid, _camera_at(18.0, 0.0, yaw), K)
    # the walls around (20, 0) were seen and no sign of L2 read there: on to L3, from afar too
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 510.0) == pytest.approx([20.0, 0.0])
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 512.0) == pytest.approx([30.0, 0.0])
    assert [name for _, name in agent.retired] == ["shop2"]
    # a new fit moves L2's place 8 m: the map was wrong about it, so it is looked for at its new place
    moved = Similarity2D(0.1, 0.0, (0.0, 8.0))
    assert _subgoal(agent, "L1", {"L0", "L1"}, moved, far, 520.0) == pytest.approx([20.0, 8.0])
    assert [s[1] for s in agent.subgoals] == ["L2", "L3", "L2"]
    # with the rule off (the paper) the seen place does not matter
    paper = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None)
    paper.parts.mapper, paper.coverage = agent.parts.mapper, agent.coverage
    assert _subgoal(paper, "L1", {"L0", "L1"}, T, far, 512.0) == pytest.approx([20.0, 0.0])


def test_a_retired_landmark_is_looked_for_farther_round_its_place_once_the_route_has_nothing_else_left():
    from types import SimpleNamespace

    from sigframe.types import CameraIntrinsics

    venue, route, venue_xy = _line_venue()  # L2 predicted at (20, 0) under T, in a corridor 6 m wide
    grid, K = _corridor_grid(), CameraIntrinsics.from_hfov(640, 480, 70)
    T, far = Similarity2D(0.1, 0.0, (0.0, 0.0)), Pose2D(2.0, 0.0, 0.0)
    agents = {}
    for widen in (None, 2.0):
        agent = _bare_agent(
            venue,
            route,
            venue_xy,
            subgoal_retire_seen=0.6,
            subgoal_patience_s=None,
            retired_widen=widen,
            subgoal_facade_score=0.4,
        )
        agent.parts.mapper, agent.coverage = SimpleNamespace(grid=grid), CameraCoverage(8.0)
        for yaw in np.linspace(0, 2 * math.pi, 8, endpoint=False):  # the robot turns about at (18, 0)
            agent.coverage.observe(grid, _camera_at(18.0, 0.0, yaw), K)
        _subgoal(agent, "L1", {"L0", "L1"}, T, far, 10.0)  # L2's walls within 5 m seen: retired
        assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 11.0) == pytest.approx([30.0, 0.0])
        agents[widen] = agent
    # L3 and L4 found: with the rule off nothing is left to go to
    assert _subgoal(agents[None], "L4", {"L0", "L1", "L3", "L4"}, T, far, 20.0) is None
    # with it L2 comes back: within 10 m most walls were seen (retired again), within 20 m they were not
    wide = agents[2.0]
    assert _subgoal(wide, "L4", {"L0", "L1", "L3", "L4"}, T, far, 20.0) == pytest.approx([20.0, 0.0])
    assert wide._look_radius == {"L2": 10.0}
    assert _subgoal(wide, "L4", {"L0", "L1", "L3", "L4"}, T, far, 21.0) == pytest.approx([20.0, 0.0])
    assert _subgoal(wide, "L4", {"L0", "L1", "L3", "L4"}, T, far, 22.0) == pytest.approx([20.0, 0.0])
    assert wide._look_radius == {"L2": 20.0} and [name for _, name in wide.retired] == ["shop2", "shop2"]
    # the viewpoints for its unseen walls now reach 20 m round its place, beyond what the robot saw
    wide.subgoal, wide.next_id = np.array([20.0, 0.0]), "L2"
    xs = [v.pose.x for v in wide._facade_viewpoints(22.0)]
    assert xs and max(abs(x - 20.0) for x in xs) > 8.0 and all(abs(x - 20.0) <= 20.0 for x in xs)
    # once the corridor is looked at along its length, L2 is retired at the widest radius and stays so
    for x in range(0, 51, 4):
        for yaw in (math.pi / 2, -math.pi / 2):
            wide.coverage.observe(grid, _camera_at(float(x), 0.0, yaw), K)
    _subgoal(wide, "L4", {"L0", "L1", "L3", "L4"}, T, far, 30.0)
    assert _subgoal(wide, "L4", {"L0", "L1", "L3", "L4"}, T, far, 31.0) is None


def test_a_loose_g_deep_in_its_block_is_searched_for_round_the_block_once_its_nearest_side_is_seen():
    """Grand'Place k15 (ours-open-world-confirm, start 0, seed 0): the library's place lay 11 m into its block,
    its sign on the far side, 19 m from the place (std 13.7 m). With run.subgoal_search_sigmas, once g's place
    is seen without its sign, Eq. 3 steers to the unseen wall or frontier nearest to g within that many std:
    round the block."""
    from types import SimpleNamespace

    from sigframe.types import CameraIntrinsics

    K = CameraIntrinsics.from_hfov(640, 480, 70)
    grid = OccupancyGrid.empty((-5, -10, 55, 30), 0.1)
    grid.log_odds[:200] = _corridor_grid().log_odds  # walls at y = -3 and 3
    grid.log_odds[200:261, 50:551] = -2.0  # a second corridor, y 10..16: the block between is 7 m deep
    grid.log_odds[199:201, 50:551] = grid.log_odds[260:262, 50:551] = 3.0
    venue, route, venue_xy = _line_venue()
    T = Similarity2D(0.1, 0.0, (0.0, 5.0))  # L2 at (20, 5): 2 m into the block, its far side 5 m away
    far = Pose2D(2.0, 0.0, 0.0)
    loose = {"subgoal_retire_seen": 0.6, "subgoal_retire_max_std_m": 1.0}  # g too loosely placed to retire
    agent = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None, subgoal_search_sigmas=2.0, **loose)
    agent.parts.mapper, agent.coverage = SimpleNamespace(grid=grid), CameraCoverage(8.0)
    g = _subgoal(agent, "L1", {"L0", "L1"}, T, far, 10.0)
    assert agent.subgoal_std * 2.0 > 5.0  # both sides within reach
    assert g == pytest.approx([20.0, 5.0])  # its place not looked at yet: g itself
    for x in range(0, 51, 2):  # the near side looked at head-on along its length
        agent.coverage.observe(grid, _camera_at(float(x), 0.0, math.pi / 2), K)
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 11.0) is g  # kept for the replanning period
    g = _subgoal(agent, "L1", {"L0", "L1"}, T, far, 20.0)
    assert g == pytest.approx([20.0, 10.0], abs=0.2)  # seen without its sign: round the block, its far side
    assert agent.retired == []
    for x in range(0, 51, 2):  # every wall looked at
        for y, yaw in ((13.0, -math.pi / 2), (13.0, math.pi / 2), (0.0, -math.pi / 2)):
            agent.coverage.observe(grid, _camera_at(float(x), y, yaw), K)
    # a frontier within reach is next (the way on into space not mapped yet), and with none there, g itself
    agent.goals.frontiers = [Frontier((20.0 + 1.5 * agent.subgoal_std, 5.0), 20.0), Frontier((52.0, 13.0), 20.0)]
    g = _subgoal(agent, "L1", {"L0", "L1"}, T, far, 30.0)
    assert g == pytest.approx([20.0 + 1.5 * agent.subgoal_std, 5.0])
    agent.goals.frontiers = agent.goals.frontiers[1:]
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 40.0) == pytest.approx([20.0, 5.0])
    # without the rule Eq. 3 steers to g itself
    plain = _bare_agent(venue, route, venue_xy, subgoal_patience_s=None, **loose)
    plain.parts.mapper, plain.coverage = agent.parts.mapper, agent.coverage
    assert _subgoal(plain, "L1", {"L0", "L1"}, T, far, 10.0) == pytest.approx([20.0, 5.0])


def test_a_place_deep_in_its_block_is_looked_for_at_the_facade_nearest_it_unless_a_frontier_leads_nearer():
    from types import SimpleNamespace

    from sigframe.types import CameraIntrinsics

    grid, K = _corridor_grid(), CameraIntrinsics.from_hfov(640, 480, 70)  # walls at y = -3 and 3
    wall, d = grid.nearest_frontage((20.0, 14.0), 20.0)
    assert wall == pytest.approx([20.0, 3.0], abs=0.15) and d == pytest.approx(11.0, abs=0.15)
    assert grid.nearest_frontage((20.0, 14.0), 8.0) is None  # no wall the robot can face within 8 m

    venue, route, venue_xy = _line_venue()
    T = Similarity2D(0.1, 0.0, (0.0, 14.0))  # L2 at (20, 14): 11 m into the block behind the wall at y = 3
    far = Pose2D(2.0, 0.0, 0.0)
    agents = {}
    for reach in (None, 20.0):
        agent = _bare_agent(venue, route, venue_xy, subgoal_retire_seen=0.6, subgoal_patience_s=None)
        agent.control = agent.control.model_copy(update={"place_facade_m": reach})
        agent.parts.mapper, agent.coverage = SimpleNamespace(grid=grid), CameraCoverage(8.0)
        for x in (17.0, 20.0, 23.0):  # looked at the facade head-on
            agent.coverage.observe(grid, _camera_at(x, 0.0, math.pi / 2), K)
        agents[reach] = agent
    # around g itself no wall is mapped: its place is never seen, g is held for good
    assert _subgoal(agents[None], "L1", {"L0", "L1"}, T, far, 10.0) == pytest.approx([20.0, 14.0])
    assert _subgoal(agents[None], "L1", {"L0", "L1"}, T, far, 11.0) == pytest.approx([20.0, 14.0])
    # judged at the facade nearest to g, which was looked at without the sign read: on to L3
    facade = agents[20.0]
    assert facade._looked_for_at(np.array([20.0, 14.0])) == pytest.approx([20.0, 3.0], abs=0.15)
    assert _subgoal(facade, "L1", {"L0", "L1"}, T, far, 10.0) == pytest.approx([20.0, 14.0])
    assert _subgoal(facade, "L1", {"L0", "L1"}, T, far, 11.0) == pytest.approx([30.0, 14.0])
    assert [name for _, name in facade.retired] == ["shop2"]
    # a frontier nearer g than that wall (plus the seen radius): the way there is not known yet, g stays
    ahead = _bare_agent(venue, route, venue_xy, subgoal_retire_seen=0.6, subgoal_patience_s=None)
    ahead.control, ahead.parts.mapper, ahead.coverage = facade.control, facade.parts.mapper, facade.coverage
    ahead.goals.frontiers = [Frontier((27.0, 12.0), 30.0)]
    assert ahead._looked_for_at(np.array([20.0, 14.0])) == pytest.approx([20.0, 14.0])
    assert _subgoal(ahead, "L1", {"L0", "L1"}, T, far, 11.0) == pytest.approx([20.0, 14.0])
    # with place_facade_walled_in, not while the corridor's open ends lead round into the space g is in
    walled = _bare_agent(venue, route, venue_xy, subgoal_retire_seen=0.6, subgoal_patience_s=None)
    walled.control = facade.control.model_copy(update={"place_facade_walled_in": True})
    walled.parts.mapper, walled.coverage = facade.parts.mapper, facade.coverage
    walled.goals.frontiers = [Frontier((0.2, 0.0), 20.0), Frontier((49.8, 0.0), 20.0)]
    assert walled._looked_for_at(np.array([20.0, 14.0])) == pytest.approx([20.0, 14.0])
    closed = dataclasses.replace(grid, log_odds=grid.log_odds.copy())
    closed.log_odds[69:132, 49:51] = closed.log_odds[69:132, 550:552] = 3.0  # both ends mapped shut
    walled.parts.mapper, walled.goals.frontiers = SimpleNamespace(grid=closed), []
    assert walled._looked_for_at(np.array([20.0, 14.0])) == pytest.approx([20.0, 3.0], abs=0.15)
    # the viewpoints for g's unseen walls face that facade too
    look = _bare_agent(venue, route, venue_xy, subgoal_facade_score=0.4)
    look.control, look.parts.mapper = facade.control, facade.parts.mapper
    look.subgoal = np.array([20.0, 14.0])
    near = look._facade_viewpoints(0.0)
    assert near and all(abs(v.pose.x - 20.0) < 5.0 and math.sin(v.pose.yaw) > 0.9 for v in near)


def test_a_viewpoint_faces_the_wall_at_a_landmarks_predicted_place_and_g_is_retired_once_looked_at():
    from types import SimpleNamespace

    from sigframe.agent.viewpoints import predicted_place_viewpoint

    grid = _corridor_grid()  # walls at y = -3 and 3
    # a shop's place behind the wall at y = 3 (inside its block): stand 3 m in front of the facade, facing it
    pose = predicted_place_viewpoint(grid, (20.0, 6.0), radius_m=8.0, distance_m=3.0)
    assert pose is not None and pose.x == pytest.approx(20.0, abs=0.3) and pose.y == pytest.approx(0.0, abs=0.3)
    assert math.sin(pose.yaw) == pytest.approx(1.0, abs=0.05)
    assert predicted_place_viewpoint(grid, (20.0, 20.0), radius_m=8.0, distance_m=3.0) is None  # no wall mapped

    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, predicted_viewpoint_score=0.5, subgoal_patience_s=None)
    agent.parts.mapper = SimpleNamespace(grid=grid)
    agent.alignment = T = Similarity2D(0.1, 0.0, (0.0, 6.0))  # L2 behind the wall at (20, 6), L3 at (30, 6)
    far = Pose2D(2.0, 0.0, 0.0)
    agent.subgoal = _subgoal(agent, "L1", {"L0", "L1"}, T, far, 10.0)
    (v,) = agent._predicted_place_viewpoints()
    assert v.instance_id == agent.place_viewpoint_id["L2"] < 0 and v.score == 0.5
    assert (v.pose.x, v.pose.y) == pytest.approx((20.0, 0.0), abs=0.3)
    agent.goals.frontiers_detected = 0  # nothing left to explore: every landmark not found gets one
    assert {w.instance_id for w in agent._predicted_place_viewpoints()} == {
        agent.place_viewpoint_id[i] for i in ("L2", "L3", "L4")
    }
    # looked at from there and not read: g moves on to L3; back, to be looked at again, once the fit moves it
    agent.goals.visited.add(v.instance_id)
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 20.0) == pytest.approx([20.0, 6.0])  # retired at this step
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 21.0) == pytest.approx([30.0, 6.0])
    assert [name for _, name in agent.retired] == ["shop2"]
    moved = Similarity2D(0.1, 0.0, (0.0, -6.0))
    assert _subgoal(agent, "L1", {"L0", "L1"}, moved, far, 30.0) == pytest.approx([20.0, -6.0])
    assert v.instance_id not in agent.goals.visited
    off = _bare_agent(venue, route, venue_xy)  # the default: no such viewpoints
    off.alignment, off.subgoal, off.next_id = T, np.array([20.0, 6.0]), "L2"
    assert off._predicted_place_viewpoints() == []


def test_the_alignments_uncertainty_weighs_eq3_between_direction_and_gain():
    p = np.array([0.0, 0.0])
    g = np.array([20.0, 0.0])
    toward = Frontier((4.0, 0.0), 28.3 * 0.2)  # on the way to g, little to see
    aside = Frontier((0.0, 4.0), 28.3)  # across it, a lot to see
    plain = REG.build("planner", "signage-aware")
    weighed = REG.build("planner", "signage-aware", subgoal_uncertainty=True)
    # a tight alignment (1 m at 20 m): Eq. 3's direction, as without the weighting
    assert weighed.frontier_utility(p, toward, g, 1.0) == pytest.approx(plain.frontier_utility(p, toward, g), rel=0.01)
    assert weighed.select_under_uncertainty(Pose2D(0, 0, 0), [toward, aside], [], g, 1.0).xy == toward.xy
    # a loose one (60 m at 20 m): mostly information gain, so the frontier with more to see wins
    assert weighed.direction_weight(p, g, 60.0) == pytest.approx(0.1)
    assert weighed.select_under_uncertainty(Pose2D(0, 0, 0), [toward, aside], [], g, 60.0).xy == aside.xy
    assert plain.select_under_uncertainty(Pose2D(0, 0, 0), [toward, aside], [], g, 60.0).xy == toward.xy
    assert weighed.direction_weight(p, None, 1.0) == 0.0  # no g: gain only, as before two landmarks


def _dead_end_grid():
    """A 40 x 30 m hall: the robot at (5, 15) between a corridor east that ends at a wall (x = 25) and one
    north that turns east above the wall to g's side; everything else unknown."""
    g = OccupancyGrid.empty((0, 0, 40, 30), 0.1)
    lo = g.log_odds
    lo[130:170, 20:240] = -2.0  # corridor east, y 13-17, x 2-24
    lo[125:130, 20:250] = lo[170:175, 80:250] = 3.0  # its walls; the north one opens at x 2-8
    lo[125:260, 240:250] = 3.0  # the dead end at x = 24-25, up to y = 26
    lo[170:220, 20:80] = -2.0  # corridor north, x 2-8, y 17-22
    lo[125:260, 10:20] = 3.0  # the west wall of both
    return g


def test_the_geodesic_direction_leads_around_a_dead_end_toward_g():
    grid = _dead_end_grid()
    g = np.array([32.0, 15.0])  # beyond the dead end
    p, pose = np.array([5.0, 15.0]), Pose2D(5.0, 15.0, 0.0)
    east = Frontier((23.5, 15.0), 28.3)  # the corridor's end, in line with g: a wall there, nothing beyond
    north = Frontier((5.0, 21.5), 28.3)  # where the way around begins
    straight = REG.build("planner", "signage-aware")
    geodesic = REG.build("planner", "signage-aware", direction="geodesic")
    # the paper's cosine: east points at g, north is square to it
    assert straight.select_under_uncertainty(pose, [east, north], [], g, None).xy == east.xy
    geodesic.observe_map(grid)
    toward = geodesic._geodesic_progress(p, g)
    assert toward(np.array(north.xy)) > 0.4  # going north shortens the way to g by half the way there
    assert toward(np.array(east.xy)) < 0  # going east lengthens it: the way to g turns back from there
    assert geodesic.select_under_uncertainty(pose, [east, north], [], g, None).xy == north.xy
    # g inside a closed room's wall (a shop's place in a block whose facade is mapped): the way there crosses
    # the wall once whichever way it goes, so the side facing g is still toward it
    room = room_grid()
    room.log_odds[30:70, 98:100] = 3.0
    geodesic.observe_map(room)
    toward = geodesic._geodesic_progress(np.array([5.0, 5.0]), np.array([15.0, 5.0]))
    assert toward(np.array([9.0, 5.0])) > 0.9 and toward(np.array([1.0, 5.0])) < -0.9
    # a map too large for the cell asked for is measured on coarser cells (bounded work, coarser answer)
    from sigframe_plugins.planners.geodesic import GeodesicProgress

    coarse = GeodesicProgress(grid, p, g, cell_m=1.0, max_cells=200)
    assert coarse.shape[0] * coarse.shape[1] <= 400 and coarse.cell_m > 2.0
    assert -1.0 <= coarse(np.array(north.xy)) <= 1.0


def test_the_navigation_cost_along_the_map_puts_a_frontier_behind_a_wall_far():
    grid = _dead_end_grid()
    pose = Pose2D(20.0, 15.0, 0.0)  # in the east corridor, 4 m short of its dead end
    behind = Frontier((26.5, 15.0), 28.3)  # 6.5 m away as the crow flies, beyond the dead end's wall
    around = Frontier((5.0, 21.5), 28.3)  # 16 m away, the corridor north, open all the way
    straight = REG.build("planner", "signage-aware")
    along = REG.build("planner", "signage-aware", navigation_cost="map")
    # the straight line puts the walled frontier within mu_radius: its hysteresis gain wins it the robot
    assert straight.select_under_uncertainty(pose, [behind, around], [], None, None).xy == behind.xy
    assert along.select_under_uncertainty(pose, [behind, around], [], None, None).xy == behind.xy  # no map yet
    along.observe_map(grid)
    assert along.select_under_uncertainty(pose, [behind, around], [], None, None).xy == around.xy
    p = np.array([pose.x, pose.y])
    d = along._map_distances(p, None)
    assert 17.0 < d.from_robot(np.array(around.xy)) < 21.5  # west to the corridor's opening, then north
    assert d.from_robot(np.array(behind.xy)) > 40.0  # the long way round the dead end (or through its wall)
    assert d.from_robot(np.array([21.0, 15.0])) == pytest.approx(1.0, abs=0.5)  # never less than the line
    # a viewpoint behind the wall is as far: U_v = beta s_v - eta d along the map
    v = Viewpoint(Pose2D(26.5, 15.0, 0.0), 0.8, 3)
    extra = d.from_robot(np.array(behind.xy)) - 6.5
    assert along.viewpoint_utility(p, v, d) == pytest.approx(straight.viewpoint_utility(p, v) - 0.1 * extra)
    with pytest.raises(ValueError, match="without a subgoal"):
        d(np.array(around.xy))


def test_a_planner_written_against_select_alone_keeps_working():
    from typing import ClassVar

    from sigframe.components import Planner
    from sigframe.registry import Params as NoParams
    from sigframe.types import Goal

    class FirstFrontier(Planner):
        """The first frontier, whatever the subgoal (a third party's planner from before the uncertainty)."""

        name: ClassVar[str] = "first-frontier"

        class Params(NoParams):
            pass

        def select(self, pose, frontiers, viewpoints, subgoal_xy):
            return Goal(frontiers[0].xy, None, "frontier", 0.0) if frontiers else None

    planner = FirstFrontier()
    f = Frontier((3.0, 1.0), 10.0)
    assert planner.select_under_uncertainty(Pose2D(0, 0, 0), [f], [], np.array([9.0, 9.0]), 4.0).xy == f.xy


def test_prediction_std_matches_monte_carlo_and_grows_with_distance_over_spread():
    from sigframe.alignment import prediction_std

    rng = np.random.default_rng(1)
    true = Similarity2D(0.1, 0.4, (5.0, -3.0))
    landmarks = np.array([[0.0, 0.0], [80.0, 0.0]])  # 8 m apart in the world
    query = np.array([[40.0, 400.0]])  # 40 m off their line
    sigma = 2.0
    hits = []
    for _ in range(4000):
        T = Similarity2D.from_two(landmarks, true.apply(landmarks) + rng.normal(0, sigma, (2, 2)))
        hits.append(T.apply(query)[0])
    spread = np.sqrt(np.mean(np.var(np.array(hits), axis=0)))
    predicted = prediction_std(landmarks, query, sigma)[0]
    assert predicted == pytest.approx(spread, rel=0.1)
    assert 10.0 < predicted < 20.0  # two close landmarks pin a far one down loosely
    wide = prediction_std(np.array([[0.0, 0.0], [400.0, 0.0], [200.0, 400.0]]), query, sigma)[0]
    assert wide < 0.3 * predicted
    assert np.isinf(prediction_std(np.array([[1.0, 1.0], [1.0, 1.0]]), query, sigma)).all()  # one distinct point


def test_no_subgoal_while_the_alignment_pins_it_down_loosely():
    venue, route, venue_xy = _line_venue()  # landmarks 10 m apart on a line
    agent = _bare_agent(venue, route, venue_xy, subgoal_max_std_m=10.0, landmark_sigma_m=3.0, subgoal_patience_s=None)
    T = Similarity2D(0.1, 0.0, (0.0, 0.0))
    far = Pose2D(0.0, 0.0, 0.0)
    # L0 and L1 (0 and 10 m) put L2 (20 m) to within 6.7 m for landmarks 3 m off
    assert _subgoal(agent, "L1", {"L0", "L1"}, T, far, 10.0) == pytest.approx([20.0, 0.0])
    strict = _bare_agent(venue, route, venue_xy, subgoal_max_std_m=5.0, landmark_sigma_m=3.0, subgoal_patience_s=None)
    assert _subgoal(strict, "L1", {"L0", "L1"}, T, far, 10.0) is None
    # a fit whose residuals are larger than the floor counts them instead
    rough = Similarity2D(0.1, 0.0, (0.0, 0.0), inliers=2, rms=6.0)
    assert _subgoal(agent, "L1", {"L0", "L1"}, rough, far, 10.0) is None


def test_viewpoints_skip_found_landmarks_but_not_weak_wrong_matches():
    from sigframe.agent.viewpoints import sign_viewpoints
    from sigframe.signage import SignageMap, TextInstance

    def inst(k, x, name, score):
        i = TextInstance(k, np.array([x, 5.0, 2.5]), np.ones(4, np.float32), None, normal=np.array([-1.0, 0.0]))
        i.note_match(name, score)
        return i

    found = inst(0, 9.8, "Alpha", 0.9)
    other_view = inst(1, 9.8, "Alpha", 0.55)  # a weak second view of the found shop, beside it
    elsewhere = inst(2, 9.8, "Beta", 0.55)  # may be a landmark not found yet
    signage = SignageMap()
    signage.update("Alpha", found, 0.9, 1.0)

    def viewpoints(visited):
        confirmed = {n: e for n, e in signage.entries.items() if e.score >= 0.65}
        return [
            v.instance_id
            for v in sign_viewpoints(
                [found, other_view, elsewhere],
                confirmed,
                room_grid(),
                visited,
                min_score=0.5,
                confirm_score=0.65,
                found_nearby_m=6.0,
                distance_m=3.0,
            )
        ]

    assert viewpoints(set()) == [2]
    # the same weak "Alpha" match far from where Alpha was found keeps its viewpoint
    signage.entries["Alpha"] = dataclasses.replace(signage.entries["Alpha"], centroid=(30.0, 30.0, 2.5))
    assert viewpoints(set()) == [1, 2]
    assert viewpoints({1}) == [2]  # visited: retired


def test_a_sign_read_only_askew_gets_a_head_on_viewpoint_in_front_of_its_wall():
    from sigframe.agent.viewpoints import facade_normal

    grid = _corridor_grid()  # walls at y = -3 and 3
    centroid = np.array([20.0, 2.9, 2.5])  # a sign on the wall at y = 3
    seen_from = np.array([14.0, -1.0])  # 57 deg off its normal
    view = (seen_from - centroid[:2]) / np.linalg.norm(seen_from - centroid[:2])
    assert facade_normal(grid, centroid, view) == pytest.approx([0.0, -1.0], abs=1e-6)
    along_view = place_viewpoint(centroid, view, grid, 3.0)
    head_on = place_viewpoint(centroid, facade_normal(grid, centroid, view), grid, 3.0)
    assert head_on.x == pytest.approx(20.0) and head_on.y == pytest.approx(-0.1)
    assert head_on.yaw == pytest.approx(math.pi / 2)  # facing the wall
    assert along_view.x < 18.0  # the askew line it was read along
    # no straight wall mapped there (a corner, or nothing): the viewing direction stands
    corner = _corridor_grid()
    corner.log_odds[100:131, 248:251] = 3.0  # a wall across the corridor meets y = 3 at x = 20
    assert facade_normal(corner, centroid, view) is None
    assert facade_normal(grid, np.array([20.0, 0.0, 2.5]), view) is None


def test_weak_signs_are_looked_at_again_once_nothing_is_left_to_explore():
    from types import SimpleNamespace

    from sigframe.signage import SignageMap, TextInstance

    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, viewpoint_min_score=0.5, revisit_min_score=0.0)
    weak = TextInstance(4, np.array([9.8, 5.0, 2.5]), np.ones(4, np.float32), None, normal=np.array([-1.0, 0.0]))
    weak.note_match("shop3", 0.2)  # read once, badly: too weak for a viewpoint while frontiers remain
    agent.signage = SignageMap()
    agent.parts.fusion = SimpleNamespace(instances=[weak])
    agent.parts.recognizer.params.gamma_recall = 0.65
    agent.parts.mapper = SimpleNamespace(grid=room_grid())
    agent.goals = SimpleNamespace(visited=set(), frontiers_detected=3)
    assert agent._viewpoints(0.0) == []
    agent.goals.frontiers_detected = 0  # explored, but for the sign it could not read
    assert [v.instance_id for v in agent._viewpoints(0.0)] == [4]
    agent.goals.visited.add(4)  # looked at again: the search may end
    assert agent._viewpoints(0.0) == []
    agent.run = agent.run.model_copy(update={"revisit_min_score": None})
    agent.goals.visited.clear()
    assert agent._viewpoints(0.0) == []  # the paper: no second look


def _passage_grid(width_m: float) -> OccupancyGrid:
    """A known 2 m wide corridor along x (walls at y = 0 and 2), open to unknown space at x = 14; a passage
    ``width_m`` wide at x 5-7 (walls mapped noisily into it, say) and a frontier beyond."""
    g = OccupancyGrid.empty((0, 0, 20, 4), 0.1)
    lo = g.log_odds
    lo[:, :140] = -2.0
    lo[:2, :140] = lo[20:22, :140] = 3.0
    narrow = int(round((1.8 - width_m) / 2 / 0.1))  # free rows 2-19
    lo[2 : 2 + narrow, 50:70] = lo[20 - narrow : 20, 50:70] = 3.0
    return g


def _keeper(planner="nearest-frontier", **control):
    from sigframe.agent.goals import GoalKeeper
    from sigframe.config import ControlSection, RunSection
    from sigframe.types import RobotSpec

    robot = RobotSpec(0.3, 0.8, 1.0, None, np.eye(4), np.eye(4))
    return GoalKeeper(
        REG.build("planner", planner),
        REG.build("frontier_detector", "grid"),
        REG.build("path_planner", "astar"),
        RunSection(seed=0, max_sim_time_s=100, stuck_limit=3),
        ControlSection(**control),
        robot,
    )


def test_a_passage_the_safety_margin_closes_is_still_a_way():
    grid = _passage_grid(0.8)  # 0.45 m from its middle to the wall cells: under radius + safety margin (0.55)
    pose = Pose2D(2.0, 1.0, 0.0)
    keeper = _keeper()
    assert keeper.update(grid, pose, 10.0, False, [], None) is None
    assert keeper.path is not None and keeper.path[-1][0] > 12.0 and keeper.tight_paths == 1
    strict = _keeper(tight_margin_m=None, stuck_min_s=0.0)
    reasons = [strict.update(grid, pose, t, False, [], None) for t in np.arange(10.0, 200.0, 2.0)]
    assert strict.path is None and "stuck" in reasons  # what episodes did before


def test_a_corridor_blocked_for_a_while_by_a_pedestrian_does_not_end_the_episode_stuck():
    grid = _passage_grid(1.8)
    clear = grid.log_odds.copy()
    grid.log_odds[2:20, 60:64] = 3.0  # someone standing across the corridor for 90 s, mapped as an obstacle
    pose, keeper = Pose2D(2.0, 1.0, 0.0), _keeper()
    reasons = [keeper.update(grid, pose, t, False, [], None) for t in np.arange(10.0, 100.0, 2.0)]
    assert keeper.path is None and keeper._failures >= 3 and set(reasons) == {None}
    grid.log_odds[:] = clear  # they walk on and the next scans clear the cells
    reasons = [keeper.update(grid, pose, t, False, [], None) for t in np.arange(100.0, 200.0, 2.0)]
    assert set(reasons) == {None} and keeper.path is not None and keeper.path[-1][0] > 12.0
    # a way that stays shut does end it, once the failures have lasted control.stuck_min_s
    shut = _passage_grid(1.8)
    shut.log_odds[2:20, 60:64] = 3.0
    forever = _keeper()
    reasons = [forever.update(shut, pose, t, False, [], None) for t in np.arange(10.0, 400.0, 2.0)]
    assert "stuck" in reasons and reasons.index("stuck") * 2.0 + 10.0 >= 10.0 + 120.0


def test_a_robot_wedged_against_the_wall_it_faces_backs_up_instead_of_cycling_through_goals():
    """Grand'Place k9 (ours-open-world-arcs, start 0, seed 0): the robot drove into a corner at 651 s, touching
    the wall it faced; each goal after was bumped into and set aside, and it never moved again in 1150 s.
    With control.backoff_after_bumps it backs straight up after that many bumped steps, whatever the goal."""
    from sigframe.types import PathCommand, VelocityCommand

    grid, pose = _passage_grid(1.8), Pose2D(2.0, 1.0, 0.0)

    def backing(command):
        return isinstance(command, VelocityCommand) and command.v < 0

    stays, driven = _keeper(), []
    for t in np.arange(10.0, 40.0, 1.0):
        stays.update(grid, pose, t, True, [], None)
        driven.append(stays.command(pose))
    assert stays.backoffs == 0 and not any(map(backing, driven))  # only ever forward along paths, or turning
    assert sum(isinstance(c, PathCommand) for c in driven) >= 5  # sent forward at the wall again and again
    keeper = _keeper(backoff_after_bumps=6, backoff_s=2.0, backoff_speed=0.2)
    commands = []
    for t in np.arange(10.0, 17.0, 1.0):  # bumped at every step: two goals set aside, and the sixth bump
        keeper.update(grid, pose, t, True, [], None)
        commands.append(keeper.command(pose))
    assert keeper.backoffs == 1 and not any(map(backing, commands[:5]))
    assert commands[5] == VelocityCommand(-0.2, 0.0) and commands[6] == VelocityCommand(-0.2, 0.0)
    keeper.update(grid, pose, 18.0, False, [], None)  # 2 s later, moved: done backing up
    assert not backing(keeper.command(pose)) and keeper.backoffs == 1


def test_clearance_after_a_straight_drive_is_zero_through_a_wall_and_grows_away_from_it():
    grid = OccupancyGrid.empty((0, 0, 4, 4), 0.1)
    grid.log_odds[:] = -2.0
    grid.log_odds[:, 25:] = 3.0  # a wall from x = 2.5
    east, north, west = grid.clearance_after((2.0, 2.0), np.radians([0.0, 90.0, 180.0]), 1.0)
    assert east == 0.0  # the line crosses the wall
    assert north == pytest.approx(0.5, abs=0.06) and west == pytest.approx(1.5, abs=0.06)
    assert grid.clearance_after((2.0, 2.0), np.radians([180.0]), 3.0)[0] == 0.0  # it would leave the grid


def _drive(grid, pose, command, dt=1.0, radius=0.3, h=0.05):
    """Integrate a velocity command as the sim's base does: a substep that would bring an occupied cell's centre
    within the footprint is not taken (the robot only turns)."""
    occupied = grid.to_world(np.argwhere(grid.log_odds >= grid.occupied_above))
    x, y, yaw = pose.x, pose.y, pose.yaw
    for _ in range(int(round(dt / h))):
        yaw += command.omega * h
        nx, ny = x + command.v * h * math.cos(yaw), y + command.v * h * math.sin(yaw)
        if np.min(np.hypot(occupied[:, 0] - nx, occupied[:, 1] - ny)) >= radius:
            x, y = nx, ny
    return Pose2D(x, y, yaw)


def test_a_robot_pressed_into_a_corner_backs_off_along_the_most_open_way_not_into_the_other_wall():
    """Grand'Place k9 (ours-open-world-paths, start 0, seed 1): the robot drove into a notch at 510 s, a wall
    ahead and another behind its back; backing straight up 214 times never moved it, for 1290 s. With
    control.backoff_heading open it turns to the map's most open line out and drives along it."""
    from sigframe.types import VelocityCommand

    truth = OccupancyGrid.empty((0, 0, 6, 6), 0.1)
    truth.log_odds[:] = -2.0
    truth.log_odds[:, 34:] = 3.0  # a wall east of the robot (cells from x = 3.4, centres from 3.45) ...
    truth.log_odds[30:, 33:] = 3.0  # ... stepping 0.1 m nearer north of y = 3: a notch
    truth.log_odds[:26, :] = 3.0  # and one south of it (cells below y = 2.6, centres up to 2.55)
    mapped = OccupancyGrid(truth.origin, truth.resolution, truth.log_odds.copy())
    mapped.log_odds[:, 32:] = mapped.log_odds[:28, :] = 3.0  # mapped thicker, into the footprint, as scans do
    start = Pose2D(3.10, 2.87, math.radians(100))  # touching all three, facing the way its path went on
    for heading, moved_at_least in (("reverse", None), ("open", 0.3)):
        keeper = _keeper(backoff_after_bumps=2, backoff_heading=heading, backoff_s=2.0, backoff_speed=0.2)
        pose, commands = start, []
        for t in np.arange(10.0, 16.0, 1.0):
            keeper.update(mapped, pose, t, bool(t < 12.0), [], None)  # bumped twice: back off
            if t >= 11.0:
                commands.append(keeper.command(pose))
                pose = _drive(truth, pose, commands[-1])
        assert keeper.backoffs == 1
        moved = math.dist((pose.x, pose.y), (start.x, start.y))
        if moved_at_least is None:  # straight back is south-east, into the other walls: it hardly moves
            assert commands[0] == VelocityCommand(-0.2, 0.0) and moved < 0.1
        else:  # it turns in place first, then drives out away from the walls (west)
            assert commands[0].v == 0.0 and commands[0].omega != 0.0
            assert moved >= moved_at_least and pose.x < start.x and pose.y > start.y


def test_a_robot_wedged_again_and_again_in_a_pocket_drives_back_out_along_its_own_track():
    """Grand'Place k9 (ours-open-world-onward, start 0, seed 1): the robot drove into a 1.2 m alcove at 894 s
    through a neck the map drew 0.1 m off. Each path out cut the neck's corner into its wall, each back-off
    along the open line went back into the alcove, and it stayed there for 900 s (111 back-offs). With
    control.retrace_after_backoffs it drives back along its own track, which was free, and does not cut its
    corners; its loops (the back-and-forth while wedged) are cut out."""
    from sigframe.types import VelocityCommand

    grid = OccupancyGrid.empty((0, 0, 10, 8), 0.1)
    lo = grid.log_odds
    lo[:] = 3.0
    lo[40:60, 0:56] = -2.0  # a 2 m corridor along y = 5 ...
    lo[15:60, 44:56] = -2.0  # ... and a pocket off it to the south, x 4.4-5.6, down to y = 1.5
    lo[:, 1:10] = 0.0  # unknown at the corridor's west end (walls round it): a frontier to go to
    track = [(x, 5.0) for x in np.arange(1.6, 5.0, 0.2)] + [(5.0, y) for y in np.arange(5.0, 2.0, -0.2)]
    wedged = Pose2D(5.0, 2.0, -math.pi / 2)

    def wedge(keeper, t0):
        for t, (x, y) in enumerate(track):  # driven in
            keeper.update(grid, Pose2D(x, y, 0.0), t0 + t, False, [], None)
        t = t0 + len(track)
        for k in range(40):  # bumped at every step, moved only by the back-offs' 0.3 m, back and forth
            pose = Pose2D(5.0, 2.0 + 0.3 * (k % 2), -math.pi / 2) if k % 5 == 0 else wedged
            keeper.update(grid, pose, t + k, True, [], None)
            if keeper.retraces:
                return t + k, pose
        return None, None

    stays = _keeper(backoff_after_bumps=2, backoff_heading="open")
    assert wedge(stays, 0.0)[0] is None and stays.retraces == 0 and stays.backoffs >= 5  # what it did before
    keeper = _keeper(backoff_after_bumps=2, backoff_heading="open", retrace_after_backoffs=3, retrace_m=5.0)
    t, pose = wedge(keeper, 0.0)
    assert t is not None and keeper.retraces == 1 and keeper.backoffs == 2
    way = keeper._retrace
    driven = sum(math.dist(a, b) for a, b in zip([(pose.x, pose.y), *way], way))
    assert 5.0 <= driven < 5.3 and way[-1][1] == pytest.approx(5.0)  # up the pocket, then along the corridor
    assert all(b[1] > a[1] for a, b in zip(way, way[1:]) if b[0] > 4.9)  # no going back and forth
    assert keeper._track[-1] == way[-1]  # the track now ends where the way back does: not retraced twice
    end, bumps, commands, path = way[-1], 0, [], [(pose.x, pose.y)]
    for step in range(60):
        keeper.update(grid, pose, t + step, False, [], None)
        if not keeper._retrace:
            break
        commands.append(keeper.command(pose))
        pose = _drive(grid, pose, commands[-1])
        bumps += math.dist((pose.x, pose.y), path[-1]) < 1e-9 and commands[-1].v > 0
        path.append((pose.x, pose.y))
    assert not keeper._retrace  # done within its time
    keeper.update(grid, pose, t + 100.0, False, [], None)  # the goals set aside while wedged are back
    assert keeper.path is not None and keeper.path[-1][0] < 2.0  # on to the frontier at the corridor's end
    assert all(isinstance(c, VelocityCommand) and c.v >= 0 for c in commands)  # turning, or driving ahead
    assert math.dist((pose.x, pose.y), end) < 0.15 and bumps == 0  # round the corner, not through it


def test_a_robot_touching_a_wall_drives_to_where_its_path_begins_before_following_it():
    """Grand'Place k9 (ours-open-world-calibrated, start 0, seed 0): the robot touched a wall ending 0.3 m
    ahead of it, its goal past the wall's end. The planner began the path at the nearest cell the path radius
    allows, and the sim's follower, looking 0.8 m ahead along it, cut the corner into the wall: bumped, goal
    set aside, no frontier left near, turning in place until it came back, 182 s lost in the episode."""
    from sigframe.types import VelocityCommand
    from sigframe_plugins.environments.sim_mall import _pure_pursuit

    grid = OccupancyGrid.empty((0, 0, 10, 8), 0.1)
    lo = grid.log_odds
    lo[:] = -2.0
    lo[30:32, :50] = 3.0  # a wall along y = 3, ending at x = 5 ...
    lo[32:, :50] = 0.0  # ... with a shop behind it, unseen
    lo[65:, 50:] = 0.0  # unknown past y = 6.5, east of its end: the frontier is to the north-east
    lo[:2, :] = lo[:, :2] = lo[:, 98:] = 3.0
    walls = grid.to_world(np.argwhere(lo >= grid.occupied_above))

    def drive(pose, command, dt=1.0, h=0.05):  # the sim's base and follower, the map's walls as its walls
        x, y, yaw, bumped = pose.x, pose.y, pose.yaw, False
        for _ in range(int(round(dt / h))):
            if isinstance(command, VelocityCommand):
                v, w = command.v, command.omega
            else:
                v, w = _pure_pursuit(Pose2D(x, y, yaw), command.waypoints, 0.8, 1.0)
            yaw += w * h
            nx, ny = x + v * h * math.cos(yaw), y + v * h * math.sin(yaw)
            if np.min(np.hypot(walls[:, 0] - nx, walls[:, 1] - ny)) >= 0.3:
                x, y = nx, ny
            else:
                bumped = True
        return Pose2D(x, y, yaw), bumped

    pose, bumped = Pose2D(4.7, 2.745, math.radians(45)), False  # 0.31 m from the wall's cells: touching
    keeper, bumps = _keeper(backoff_after_bumps=6, backoff_heading="open"), 0
    for t in np.arange(0.0, 8.0, 1.0):
        keeper.update(grid, pose, t, bumped, [], None)
        pose, bumped = drive(pose, keeper.command(pose))
        bumps += bumped
    assert bumps == 0 and pose.y > 4.0 and pose.x > 5.0  # round the wall's end, on its way north


def test_explored_waits_one_replanning_for_the_viewpoints_offered_once_no_frontier_is_left():
    grid = OccupancyGrid.empty((0, 0, 10, 10), 0.1)  # a closed room: nothing left to explore
    grid.log_odds[:] = -2.0
    grid.log_odds[:3, :] = grid.log_odds[-3:, :] = grid.log_odds[:, :3] = grid.log_odds[:, -3:] = 3.0
    pose, keeper = Pose2D(5.0, 5.0, 0.0), _keeper("signage-aware")
    assert keeper.update(grid, pose, 10.0, False, [], None) is None and keeper.frontiers_detected == 0
    look = Viewpoint(Pose2D(5.0, 7.0, math.pi / 2), 0.2, -1_000_001)  # made from that: a wall not seen head-on
    assert keeper.update(grid, pose, 12.0, False, [look], None) is None and keeper.goal.kind == "viewpoint"
    again = _keeper()
    assert again.update(grid, pose, 10.0, False, [], None) is None
    assert again.update(grid, pose, 12.0, False, [], None) == "explored"


def test_at_a_reached_viewpoint_the_robot_turns_to_face_the_sign_before_it_moves_on():
    from sigframe.agent.goals import GoalKeeper
    from sigframe.config import ControlSection, RunSection
    from sigframe.types import Goal, RobotSpec, VelocityCommand

    grid = room_grid()  # a frontier in the doorway at x = 10 is left to explore
    keeper = GoalKeeper(
        REG.build("planner", "signage-aware"),
        REG.build("frontier_detector", "grid"),
        REG.build("path_planner", "astar"),
        RunSection(seed=0, max_sim_time_s=100),
        ControlSection(),
        RobotSpec(0.3, 0.8, 1.0, None, np.eye(4), np.eye(4)),
    )
    sign = Viewpoint(Pose2D(5.0, 5.0, math.pi / 2), 0.5, 7)  # stand at (5, 5), face the wall at y = 10
    keeper.goal, keeper.path = Goal((5.0, 5.0), math.pi / 2, "viewpoint", 4.5, 7), [(5.0, 5.0)]
    arrived = Pose2D(5.2, 5.1, 0.0)  # there, facing east, along the way it came
    assert keeper.update(grid, arrived, 10.0, False, [sign], None) is None
    assert keeper.goal.ref == 7 and 7 not in keeper.visited  # not looked at yet: it stays the goal
    cmd = keeper.command(arrived)
    assert isinstance(cmd, VelocityCommand) and cmd.v == 0.0 and cmd.omega > 0  # turning left, toward +y
    facing = Pose2D(5.2, 5.1, math.pi / 2 - 0.1)
    assert keeper.update(grid, facing, 12.0, False, [sign], None) is None
    assert 7 in keeper.visited and keeper.goal.kind == "frontier"  # looked at: on to the doorway


def test_with_the_viewpoint_hysteresis_beta_decides_between_a_near_sign_and_a_near_frontier():
    frontier = Frontier((5.0, 0.0), 30.0)  # 5 m ahead, straight toward the next landmark
    viewpoint = Viewpoint(Pose2D(0.0, 5.0, 0.0), 0.7, 3)  # 5 m aside, a sign candidate scoring 0.7
    pose, g = Pose2D(0.0, 0.0, 0.0), np.array([40.0, 0.0])  # h(f) = 1: f lies on the way to g

    def choice(beta, hysteresis):
        planner = REG.build("planner", "signage-aware", beta=beta, viewpoint_hysteresis=hysteresis)
        return planner.select(pose, [frontier], [viewpoint], g).kind

    assert [choice(b, False) for b in (3, 9, 15)] == ["frontier"] * 3  # Eq. 4 as written: beta never matters here
    assert [choice(b, True) for b in (3, 9, 15)] == ["frontier", "viewpoint", "viewpoint"]


def test_explored_fraction_counts_known_free_floor():
    from sigframe.harness.oracle import explored_fraction
    from sigframe.mapping import FREE

    truth = _two_shop_truth()
    grid = OccupancyGrid.empty((-1.0, -6.0, 31.0, 11.0), 0.1)
    assert explored_fraction(truth, grid) == 0.0
    grid.log_odds[:, : grid.to_cell(np.array([15.0, 0.0]))[0, 1]] = -2.0  # everything west of x = 15 seen free
    assert grid.state_at((5.0, 0.0)) == FREE
    # walkable floor west of x = 15 (less Gamma, 3 x 4 m, and the west half of Alpha, 3 x 4 m) over all of it (less 48 m^2 of shops)
    expected = (15 * 15 - 12 - 12) / (30 * 15 - 24 - 12 - 12)
    assert explored_fraction(truth, grid) == pytest.approx(expected, abs=0.02)


def test_the_agent_runs_without_ground_truth(tmp_path):
    """A replay- or robot-like environment has no truth: the same agent runs, the truth-free metrics come out."""
    from conftest import REPO

    from sigframe import hookimpl
    from sigframe.config import read_yaml, resolve_config
    from sigframe.harness.run import run_episode
    from sigframe.registry import build_registry
    from sigframe_plugins.environments.sim_mall import SimMall

    class BlindMall(SimMall):
        """The simulated mall with its truth withheld, as a recorded bag or a robot would be."""

        name = "blind-mall"

        def ground_truth(self):
            return None

        def truth(self):
            raise AssertionError("the episode read ground truth")

        def true_pose(self):
            raise AssertionError("the episode read the true pose")

    registry = build_registry()
    registry.add(BlindMall)
    data, _ = read_yaml(REPO / "examples" / "explore-scene1.yaml")
    data["environment"]["name"] = "blind-mall"
    data["run"]["max_sim_time_s"] = 25
    cfg = resolve_config(data, registry)
    steps = []

    class Counter:
        @hookimpl
        def sigframe_episode_step(self, episode, step):
            steps.append(step.t)

    metrics = run_episode(cfg, tmp_path / "blind", show_progress=False, observers=[Counter()])
    assert metrics["stop_reason"] == "time_limit" and metrics["sim_time_s"] >= 25
    assert metrics["signs_total"] is None and metrics["signs_recognized"] is None and metrics["coverage"] is None
    assert metrics["landmarks_on_map"] == 4 and isinstance(metrics["landmarks_recognized"], list)
    assert metrics["path_length_m"] > 3.0  # from odometry
    assert len(steps) == len(json.loads((tmp_path / "blind" / "trajectory.json").read_text())["trajectory"])
    assert json.loads((tmp_path / "blind" / "metrics.json").read_text())["stop_reason"] == "time_limit"
    assert (tmp_path / "blind" / "trajectory.png").stat().st_size > 10_000  # drawn over the robot's own map


def test_method_presets_validate_and_bad_ones_are_refused(tmp_path, cli):
    from conftest import REPO

    from sigframe.config import load_config
    from sigframe.errors import ConfigError
    from sigframe.harness.methods import Method, presets

    names = [m.label for m in presets()]
    assert {"ours", "rrt-exploration", "nearest-frontier", "beta3", "beta15"} <= set(names)
    for method in presets():  # every preset turns the shipped config into a valid one
        load_config(REPO / "examples" / "explore-scene2.yaml", list(method.overrides))
    assert Method.parse("rrt-exploration").overrides == ("planner.name=rrt-exploration",)
    assert Method.parse("mine: planner.params.beta=4") == Method("mine", ("planner.params.beta=4",))
    own = tmp_path / "slow.yaml"
    own.write_text("description: slower robot\nset: [environment.params.robot.v_max=0.4]\n")
    assert Method.parse(str(own)) == Method("slow", ("environment.params.robot.v_max=0.4",), "slower robot")
    # an ablation extends a preset and names only what it changes; a file of one's own may extend one beside it
    strict = Method.parse("ours-open-world-strict").overrides
    assert strict[: len(Method.parse("ours-open-world").overrides)] == Method.parse("ours-open-world").overrides
    assert strict[-1] == "run.unrestricted_accept=0.9"
    (tmp_path / "slower.yaml").write_text("extends: slow\nset: [run.max_sim_time_s=60]\n")
    assert Method.parse(str(tmp_path / "slower.yaml")).overrides == (
        "environment.params.robot.v_max=0.4",
        "run.max_sim_time_s=60",
    )
    (tmp_path / "loop.yaml").write_text("extends: loop\nset: []\n")
    with pytest.raises(ConfigError, match="extends itself in a loop"):
        Method.parse(str(tmp_path / "loop.yaml"))
    (tmp_path / "orphan.yaml").write_text("extends: nowhere\nset: []\n")
    with pytest.raises(ConfigError, match="extends 'nowhere': no such preset.*shipped: .*ours-open-world"):
        Method.parse(str(tmp_path / "orphan.yaml"))
    own.write_text("description: x\nsett: []\n")
    with pytest.raises(ConfigError, match="unknown keys sett"):
        Method.parse(str(own))
    with pytest.raises(ConfigError, match="no such method file"):
        Method.parse(str(tmp_path / "absent.yaml"))
    res = cli("methods", "--json")
    assert res.exit_code == 0 and {m["name"] for m in json.loads(res.output)} == set(names)


def test_the_readme_names_every_shipped_preset():
    """The README's command table lists the presets `sigframe methods` ships, so a new one is not left out."""
    from conftest import REPO

    from sigframe.harness.methods import presets

    row = next(
        line
        for line in (REPO / "README.md").read_text(encoding="utf-8").splitlines()
        if line.startswith("| `sigframe methods")
    )
    missing = [m.label for m in presets() if f"`{m.label}`" not in row]
    assert not missing, f"README's `sigframe methods` row lacks {', '.join(missing)}"


def _row_of_shops(*shops: tuple[str, float]):
    """A world truth of shops in a row along y = 0, each 6 m wide with its sign at (x, 0) facing +y."""
    from sigframe.truth import ShopTruth, SignTruth, WorldTruth

    truths, signs = [], []
    for k, (name, x) in enumerate(shops):
        sign = SignTruth(f"sign_{k}", name, f"s{k}", True, (x, 0.0, 3.0), (0.0, 1.0), 4.0, 1.0, "test")
        outline = ((x - 3, -8), (x + 3, -8), (x + 3, 0), (x - 3, 0))
        truths.append(ShopTruth(f"s{k}", name, outline, ((x - 3, 0), (x + 3, 0)), (sign.id,)))
        signs.append(sign)
    return WorldTruth("row", (), (), (), tuple(truths), tuple(signs))


def test_the_scorer_judges_by_the_sign_a_recognition_belongs_to():
    from sigframe.harness.scoring import judge_recognition

    truth = _row_of_shops(("Alpha", 0.0), ("Beta", 6.0), ("Gamma Express", 12.0))
    on_map = {"Alpha", "Beta"}
    assert judge_recognition(truth, "Alpha", (0.5, 0.8, 3.0), on_map).right  # at its own sign
    off = judge_recognition(truth, "Alpha", (11.0, 1.0, 3.0), on_map)  # the off-map shop's sign, 11 m from Alpha's
    assert (off.kind, off.owner) == ("off_map", "Gamma Express")
    mixed = judge_recognition(truth, "Alpha", (5.2, 0.5, 3.0), on_map)  # nearer Beta's sign than its own (5.2 m)
    assert (mixed.kind, mixed.owner) == ("confusion", "Beta")
    nowhere = judge_recognition(truth, "Alpha", (40.0, 30.0, 3.0), on_map)
    assert (nowhere.kind, nowhere.owner) == ("off_map", None)


def test_a_better_view_of_another_sign_moves_a_landmark_and_says_so():
    from types import SimpleNamespace

    from sigframe.signage import Match, SignageMap, TextInstance

    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, unrestricted_accept=None, candidate_radius_m=None)
    scores = {0: 0.6, 1: 0.9, 2: 0.7}  # instance 0: another shop's sign; 1: shop1's own; 2: a weaker third sign
    agent.parts.recognizer = SimpleNamespace(
        params=SimpleNamespace(h=4, gamma_recall=0.5), rank=lambda ev, cands: [Match("shop1", scores[ev.id])]
    )
    agent.signage, agent._rejected, agent.recognitions = SignageMap(), set(), []
    agent.id_of_name = {lm.name: lm.id for lm in venue.landmarks}

    def seen(k, x):
        inst = TextInstance(k, np.array([x, 5.0, 2.5]), np.ones(2), None)
        inst.evidence = lambda: SimpleNamespace(id=k)
        return agent._recognise(inst, 10.0 * (k + 1))

    first, moved, weaker, again = seen(0, 3.0), seen(1, 12.0), seen(2, 30.0), seen(1, 12.0)
    assert not first.regrounded and moved.regrounded and weaker is None and again is None
    assert agent.found["L1"] == pytest.approx([12.0, 5.0]) and agent.signage.entries["shop1"].instance_id == 1
    assert [r.instance_id for r in agent.recognitions] == [0, 1]


def test_text_seen_in_one_frame_names_no_landmark_until_seen_in_another():
    """run.recognition_min_views: at the scene2 mall one view of the first character of an off-map shop's
    sign, a fresh instance not yet merged with the rest of its sign, named the landmark 泰潮 at 0.564."""
    from types import SimpleNamespace

    from sigframe.signage import Match, SignageMap, TextInstance

    venue, route, venue_xy = _line_venue()
    agent = _bare_agent(venue, route, venue_xy, unrestricted_accept=None, candidate_radius_m=None)
    agent.run = agent.run.model_copy(update={"recognition_min_views": 2})
    agent.parts.recognizer = SimpleNamespace(
        params=SimpleNamespace(h=4, gamma_recall=0.5), rank=lambda ev, cands: [Match("shop1", 0.9)]
    )
    agent.signage, agent._rejected, agent.recognitions = SignageMap(), set(), []
    agent.id_of_name = {lm.name: lm.id for lm in venue.landmarks}

    def view(k, t):
        inst = TextInstance(k, np.array([12.0, 5.0, 2.5]), np.ones(2), None, seen_at={t})
        inst.evidence = lambda: SimpleNamespace(id=k)
        return inst

    sign = view(0, 10.0)
    assert agent._recognise(sign, 10.0) is None and not agent.signage.entries
    assert (sign.best_name, sign.best_score) == ("shop1", 0.9)  # still a candidate for a closer look
    sign.absorb(view(1, 10.0))  # another region of the same frame
    assert sign.views == 1 and agent._recognise(sign, 10.0) is None
    sign.absorb(view(2, 11.0))
    assert sign.views == 2 and agent._recognise(sign, 11.0).name == "shop1"
    assert agent.signage.entries["shop1"].instance_id == 0


def test_a_weak_reading_of_a_landmark_outside_eq1s_candidates_can_still_ask_for_a_closer_look():
    """run.viewpoint_scores all_landmarks: at procedural-a the true sign of 鳳仔, read weakly (0.305) once the
    route had gone on past it, got no viewpoint until one frontier was left (962 s): its s_v was its match
    among Eq. 1's candidates, which 鳳仔 was not one of. With placed_near only the landmarks the aligned map
    puts near the sign count: off-map signs matching one of many names weakly sent the robot to 37 of them at
    procedural-b."""
    from types import SimpleNamespace

    from sigframe.signage import Match, SignageMap, TextInstance

    venue, route, venue_xy = _line_venue()
    # shop4: found elsewhere; the sign at (30, 5) is 5 m from shop3's predicted place, 11 m from shop2's
    wide = [Match("shop4", 0.35), Match("shop2", 0.3), Match("shop3", 0.25), Match("shop1", 0.1)]

    def rank(evidence, candidates):
        return [m for m in wide if candidates is None or m.name in candidates]

    def s_v(aligned=False, sigmas=2.0, **run):
        from sigframe.config import ControlSection

        agent = _bare_agent(venue, route, venue_xy, unrestricted_accept=None, candidate_radius_m=None, **run)
        agent.control = ControlSection(unfound_place_sigmas=sigmas)
        if aligned:  # 100 map units = 10 m, known exactly: each place's std is the 5 m floor
            agent.alignment = Similarity2D(0.1, 0.0, (0.0, 0.0), covariance=np.zeros((4, 4)))
        agent.parts.recognizer = SimpleNamespace(params=SimpleNamespace(h=1, gamma_recall=0.5), rank=rank)
        agent.signage, agent._rejected, agent.recognitions = SignageMap(), set(), []
        agent.id_of_name = {lm.name: lm.id for lm in venue.landmarks}
        agent.signage.update("shop4", TextInstance(9, np.array([40.0, 0.0, 2.5]), np.ones(2), None), 0.9, 1.0)
        agent.last_id = "L0"  # Eq. 1's candidates: shop0 and shop1
        inst = TextInstance(0, np.array([30.0, 5.0, 2.5]), np.ones(2), None, seen_at={10.0})
        inst.evidence = lambda: SimpleNamespace(id=0)
        assert agent._recognise(inst, 10.0) is None  # nothing passes gamma_recall either way
        return inst.best_name, inst.best_score

    assert s_v() == ("shop1", 0.1)  # the paper: its best candidate, under viewpoint_min_score
    assert s_v(viewpoint_scores="all_landmarks") == ("shop2", 0.3)  # the best landmark not found yet
    # within 2 sigma (10 m) of its predicted place: shop3, not shop2; nothing is placed before the alignment
    assert s_v(aligned=True, viewpoint_scores="placed_near") == ("shop3", 0.25)
    assert s_v(aligned=True, viewpoint_scores="placed_near", sigmas=3.0) == ("shop2", 0.3)
    assert s_v(viewpoint_scores="placed_near") == ("shop1", 0.1)


def test_the_scorer_counts_a_landmark_by_where_the_agent_ends_holding_it():
    from types import SimpleNamespace

    from sigframe.agent.core import Recognition
    from sigframe.harness.scoring import EpisodeScorer

    world = _row_of_shops(("Alpha", 0.0), ("Beta", 20.0), ("Alphaville", 40.0))
    scorer = EpisodeScorer()
    scorer.truth = SimpleNamespace(truth=lambda: world, true_pose=lambda: Pose2D(0.0, 0.0, 0.0))
    episode = SimpleNamespace(agent=SimpleNamespace(venue=SimpleNamespace(names=("Alpha", "Beta"))))

    def grounded(t, name, x, regrounded=False):
        r = Recognition(t, name, name, 0.9, (x, 0.5, 3.0), int(t), regrounded)
        scorer.sigframe_episode_step(episode, SimpleNamespace(t=t, recognitions=[r]))

    grounded(10.0, "Alpha", 40.0)  # first read off Alphaville's sign, an off-map shop
    grounded(30.0, "Alpha", 0.2, regrounded=True)  # a better view of its own sign moves it there
    grounded(50.0, "Beta", 20.0)  # right, then moved to Alphaville's sign by a view that scored higher
    grounded(70.0, "Beta", 40.0, regrounded=True)
    assert scorer._found_since({"Alpha", "Beta"}) == {"Alpha": 30.0}
    assert scorer._found_since({"Beta"}) == {}  # Alpha right, but the alignment dropped it: not claimed
    assert [v.kind for _, v in scorer.verdicts] == ["off_map", "right", "right", "off_map"]


def test_the_gym_pays_a_landmark_once_at_its_own_sign():
    from types import SimpleNamespace

    from sigframe.agent.core import Recognition
    from sigframe.gym import SimMallEnv

    world = _row_of_shops(("Alpha", 0.0), ("Alphaville", 40.0))
    paid = {}
    for mode in ("correct", "recognised", "wrong-penalised"):
        env = SimMallEnv.__new__(SimMallEnv)
        env.reward_mode, env._truth, env._rewarded = mode, SimpleNamespace(truth=lambda: world), set()
        groundings = [(40.0, False), (0.2, True), (40.0, True), (0.1, True)]  # off-map sign, own, off-map, own
        paid[mode] = [
            env._reward(Recognition(1.0, "Alpha", "L0", 0.9, (x, 0.5, 3.0), 0, moved)) for x, moved in groundings
        ]
    assert paid == {
        "correct": [0.0, 1.0, 0.0, 0.0],
        "recognised": [1.0, 0.0, 0.0, 0.0],
        "wrong-penalised": [-1.0, 1.0, -1.0, 0.0],
    }


def test_unknown_space_is_walled_in_only_where_no_way_into_it_crosses_no_mapped_wall_or_no_frontier_leads_in():
    grid = OccupancyGrid.empty((-5, -5, 45, 35), 0.1)
    grid.log_odds[50:301, 50:351] = -2.0  # a hall, x 0..30, y 0..25
    grid.log_odds[100:201, 100:201] = 0.0  # a block in it, x 5..15, y 5..15, its inside unknown
    for rows, cols in ((slice(99, 101), slice(99, 202)), (slice(200, 202), slice(99, 202))):
        grid.log_odds[rows, cols] = 3.0  # its walls along x
    for rows, cols in ((slice(99, 202), slice(99, 101)), (slice(99, 202), slice(200, 202))):
        grid.log_odds[rows, cols] = 3.0  # and along y
    grid.log_odds[49:51, 49:352] = grid.log_odds[300:302, 49:352] = grid.log_odds[49:302, 49:51] = 3.0
    assert grid.walled_in((10.0, 10.0))  # the block's inside: every side mapped
    region, _, _, k = grid.unknown_region((10.0, 10.0))  # what is judged: the block's inside, in 1 m cells
    assert k == 10 and 64 <= region.sum() <= 100
    assert grid.unknown_region((20.0, 10.0)) is None  # free space: no unknown space round it
    assert not grid.walled_in((20.0, 10.0))  # free space
    assert not grid.walled_in((10.0, 5.0))  # on a wall
    # the hall's east side (x = 30) is not mapped yet: the space beyond it is unexplored, a frontier leads in
    assert not grid.walled_in((38.0, 10.0))
    assert not grid.walled_in((100.0, 100.0))  # beyond the mapped extent: that same unknown space
    # counting only the planner's frontiers as ways in: one on the east side opens what is beyond it, not the
    # block; with none there (a side seen along its length, not yet mapped as wall) the space beyond is closed
    assert not grid.walled_in((38.0, 10.0), [(29.5, 10.0)])
    assert grid.walled_in((10.0, 10.0), [(29.5, 10.0)])
    assert grid.walled_in((38.0, 10.0), [])
    grid.log_odds[49:302, 350:352] = 3.0  # the east side mapped: the hall is closed, what is beyond walled in
    assert grid.walled_in((38.0, 10.0))
    # a gap in the block's wall narrower than a coarse cell is closed, a door of 3 m opens the block
    grid.log_odds[99:101, 140:144] = -2.0
    assert grid.walled_in((10.0, 10.0))
    grid.log_odds[99:101, 130:160] = -2.0
    assert not grid.walled_in((10.0, 10.0))
    assert not grid.walled_in((10.0, 10.0), [(29.5, 10.0), (9.5, 4.5)])  # a frontier at the door
    assert grid.walled_in((10.0, 10.0), [(29.5, 10.0)])
    assert grid.walled_in((10.0, 10.0), gap_m=4.0)  # unless the gaps closed are wider
