"""Signage understanding: spotter, priors, recognizers, h-hop restriction, fusion, recall bench."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from sigframe import default_registry
from sigframe.errors import InputError
from sigframe.signage import PriorPool, TextEvidence, candidate_names
from sigframe.types import CameraIntrinsics, Observation, Pose2D

REG = default_registry()
SHARED = Path(__file__).resolve().parents[2] / "shared" / "data" / "signage-explore"


@pytest.fixture(scope="module")
def spotter():
    return REG.build("spotter", "ppocr")


@pytest.fixture(scope="module")
def scene2():
    # the landmarks-only world: the 9 signs the paper's AnyText priors were made for
    env = REG.build("environment", "sim-mall", world={"source": "scene2", "layout": "landmarks-only", "pedestrians": 0})
    env.reset(0)
    yield env
    env.close()


def sign_region(spotter, obs, sign):
    """The detected region nearest to where the sign projects."""
    regions = spotter.spot(obs.rgb)
    T = np.linalg.inv(obs.world_T_camera)
    p = T @ np.array([*sign.centre, 1.0])
    uv = (obs.intrinsics.matrix() @ p[:3]) / p[2]
    return min(regions, key=lambda r: np.hypot(*(r.quad.mean(0) - uv[:2]))) if regions else None


def _briketenia() -> np.ndarray:
    """The name Briketenia in a plain font, as an RGB frame."""
    from sigframe_plugins.generators import _plain_render

    return np.ascontiguousarray(np.asarray(_plain_render("Briketenia", 64)))


def test_spotter_reads_text_and_gives_unit_features(spotter):
    regions = spotter.spot(_briketenia())
    assert len(regions) == 1
    r = regions[0]
    assert r.text == "Briketenia" and r.score > 0.9
    assert r.feature.shape == (120,) and np.linalg.norm(r.feature) == pytest.approx(1.0, abs=1e-5)
    assert r.char_probs.ndim == 1 and np.linalg.norm(r.char_probs) == pytest.approx(1.0, abs=1e-5)


def test_spinning_threads_read_as_the_default_ones(spotter):
    img = _briketenia()
    spinning = REG.build("spotter", "ppocr", thread_spinning=True)
    for s, wanted in ((spotter, "0"), (spinning, "1")):
        assert s._det.get_session_options().get_session_config_entry("session.intra_op.allow_spinning") == wanted
    a, b = spotter.spot(img), spinning.spot(img)
    assert [r.text for r in a] == [r.text for r in b] == ["Briketenia"]
    assert np.allclose(a[0].feature, b[0].feature, atol=1e-5)


def test_frame_with_no_text_and_bad_images(spotter):
    assert spotter.spot(np.full((480, 640, 3), 128, np.uint8)) == []
    with pytest.raises(InputError, match="RGB image"):
        spotter.spot(np.zeros((0, 0, 3), np.uint8))
    with pytest.raises(InputError, match="RGB image"):
        spotter.spot(np.zeros((10, 10), np.uint8))


def test_int8_detector_reads_the_simulated_signs_as_fp32_does(spotter, scene2, tmp_path, monkeypatch):
    monkeypatch.setenv("SIGFRAME_CACHE", str(tmp_path))
    int8 = REG.build("spotter", "ppocr", det_precision="int8")
    assert int8._det_model.parent == tmp_path / "models" and int8._det_model.exists()
    assert int8.fingerprint() != spotter.fingerprint()  # priors of the two are cached apart
    same = total = 0
    for sign in scene2.truth().landmark_signs:
        for distance in (4.0, 8.0):
            try:
                obs = scene2.set_pose(sign.viewing_pose(distance))
            except InputError:  # that spot is inside a wall or a shop
                continue
            fp32_texts = {r.text for r in spotter.spot(obs.rgb)}
            if sign.text not in fp32_texts:
                continue
            total += 1
            same += sign.text in {r.text for r in int8.spot(obs.rgb)}
    assert total >= 8 and same >= total - 1, (same, total)
    built = int8._det_model.stat().st_mtime_ns
    assert REG.build("spotter", "ppocr", det_precision="int8")._det_model.stat().st_mtime_ns == built  # cached


def test_int8_calibration_folder_errors(tmp_path, monkeypatch):
    monkeypatch.setenv("SIGFRAME_CACHE", str(tmp_path / "cache"))
    with pytest.raises(InputError, match="det_calibration_dir: .* is not a folder"):
        REG.build("spotter", "ppocr", det_precision="int8", det_calibration_dir=str(tmp_path / "missing"))
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="has no images"):
        REG.build("spotter", "ppocr", det_precision="int8", det_calibration_dir=str(tmp_path / "empty"))
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "frame.png").write_bytes(b"not a png")
    with pytest.raises(InputError, match="frame.png: cannot decode calibration image"):
        REG.build("spotter", "ppocr", det_precision="int8", det_calibration_dir=str(tmp_path / "bad"))


def test_retrieval_ranks_the_right_name_first_on_rendered_signs(spotter, scene2):
    names = sorted(s.name for s in scene2.truth().shops)
    rec = REG.build("recognizer", "retrieval", use_cache=False)
    rec.prepare(names, spotter, REG.build("generator", "font"))
    correct = total = 0
    for sign in scene2.truth().landmark_signs:
        if not sign.id.startswith("sign_"):
            continue
        obs = scene2.set_pose(sign.viewing_pose(5.0))
        region = sign_region(spotter, obs, sign)
        if region is None:
            continue
        total += 1
        ranked = rec.rank(TextEvidence.of(region))
        correct += ranked[0].name == sign.text
    assert total >= 7 and correct / total >= 0.8, (correct, total)


def test_h_hop_restriction_changes_the_candidates(spotter):
    from sigframe.venue.model import Landmark, VenueMap
    from sigframe.venue.topology import build_topological_graph

    venue = VenueMap(
        tuple(Landmark(f"L{i}", n, (100.0 * i, 0.0)) for i, n in enumerate(["Alpha", "Beta", "Gamma", "Delta"])),
        "image",
        "t",
    )
    graph = build_topological_graph(venue, 150)
    assert candidate_names(graph, None, 1) is None
    assert candidate_names(graph, "L0", 1) == {"Alpha", "Beta"}
    assert candidate_names(graph, "L1", 1) == {"Alpha", "Beta", "Gamma"}
    rec = REG.build("recognizer", "ocr-edit")
    rec.prepare(venue.names, None, None)
    ev = TextEvidence(np.zeros(1), None, (("Delta", 1.0),))
    assert rec.rank(ev)[0].name == "Delta"
    restricted = rec.rank(ev, candidate_names(graph, "L0", 1))
    assert {m.name for m in restricted} == {"Alpha", "Beta"}  # Delta is out of reach


def test_mixed_scripts_and_symbols_get_priors(spotter):
    pool = PriorPool.build(
        ["Café & Co 茶", "7-Eleven", "H&M"], spotter, REG.build("generator", "synth", variants=2), use_cache=False
    )
    assert set(pool.names) == {"Café & Co 茶", "7-Eleven", "H&M"}
    assert all(e.features.shape[1] == 120 for e in pool.entries.values())


def test_prior_folder_missing_a_name(tmp_path):
    from PIL import Image

    Image.new("RGB", (64, 32), "white").save(tmp_path / "a.png")
    (tmp_path / "names.csv").write_text("file,name\na.png,Alpha\n", encoding="utf-8")
    gen = REG.build("generator", "folder", path=str(tmp_path))
    assert len(gen.generate("Alpha")) == 1
    with pytest.raises(InputError, match=r"no prior image for 'Beta' .* \(it has: Alpha\)"):
        gen.generate("Beta")
    assert REG.build("generator", "folder", path=str(tmp_path), on_missing="skip").generate("Beta") == []
    with pytest.raises(InputError, match="is not a folder"):
        REG.build("generator", "folder", path=str(tmp_path / "nope")).generate("Alpha")


@pytest.mark.skipif(
    not SHARED.exists() and not os.environ.get("CI"),
    reason="the paper's AnyText priors live in the shared data folder beside the repo",
)
def test_diffusion_rr_with_the_papers_anytext_priors_on_simulated_scene2(spotter, scene2):
    names = sorted(s.name for s in scene2.truth().shops)
    rec = REG.build("recognizer", "retrieval", use_cache=False)
    gen = REG.build(
        "generator",
        "folder",
        path=str(SHARED / "anytext_priors"),
        names_csv=str(SHARED / "names.csv"),
        on_missing="skip",
    )
    rec.prepare(names, spotter, gen)
    assert "Circle K" not in rec.pool.names and len(rec.pool.names) == 8  # the priors show 十和田 instead
    hits = total = 0
    for sign in scene2.truth().landmark_signs:
        if not sign.id.startswith("sign_") or sign.text not in rec.pool.names:
            continue
        region = sign_region(spotter, scene2.set_pose(sign.viewing_pose(5.0)), sign)
        if region is None:
            continue
        total += 1
        hits += rec.rank(TextEvidence.of(region))[0].name == sign.text
    assert total >= 6 and hits / total >= 0.5, (hits, total)


def test_signs_passed_far_askew_are_read_on_the_rectified_walls(spotter, scene2):
    from sigframe.rectify import WallViewParams, spot_with_wall_views

    camera = walls = views = 0
    for sign in scene2.truth().landmark_signs:
        if not sign.id.startswith("sign_"):
            continue
        for side in (1, -1):  # 75 deg off the normal, the camera turned 25 deg along the wall
            try:
                obs = scene2.set_pose(sign.viewing_pose(5.0, side * 75.0, yaw_offset=-side * math.radians(25)))
            except InputError:
                continue
            views += 1
            camera += sign.text in {r.text for r in spotter.spot(obs.rgb)}
            found = spot_with_wall_views(spotter, obs, WallViewParams())
            walls += sign.text in {r.text for r in found}
            for r in found:  # in the camera's image, where fusion looks up their depth
                k = obs.intrinsics
                assert (r.quad >= 0).all() and (r.quad[:, 0] < k.width).all() and (r.quad[:, 1] < k.height).all()
    assert views >= 16
    assert camera <= 3 and walls >= camera + 5, (camera, walls, views)


# ---------------------------------------------------------------- fusion


def _obs(depth_value, t=0.0, yaw=0.0):
    K = CameraIntrinsics.from_hfov(640, 480, 70.5)
    depth = np.full((480, 640), depth_value, np.float32)
    # camera at the origin looking along world +x (OpenCV axes: x right, y down, z forward)
    R = np.array([[0, 0, 1], [-1, 0, 0], [0, -1, 0]], float)
    c, s = math.cos(yaw), math.sin(yaw)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    T = np.eye(4)
    T[:3, :3] = Rz @ R
    return Observation(t, Pose2D(0, 0, yaw), None, depth, K, T, None, np.eye(4))


def _region(cx, cy, feature, text="X"):
    from sigframe.types import TextRegion

    quad = np.array([[cx - 40, cy - 15], [cx + 40, cy - 15], [cx + 40, cy + 15], [cx - 40, cy + 15]], float)
    f = np.asarray(feature, np.float32)
    return TextRegion(quad, text, 0.9, 0.9, f / np.linalg.norm(f), None)


def test_fusion_merges_two_views_of_one_sign_and_keeps_two_signs_apart():
    fusion = REG.build("fusion", "ovir3d")
    a = _region(320, 240, [1, 0.1, 0])
    fusion.integrate([a], _obs(5.0, t=0.0))
    # the same sign from a slightly different view: similar feature, same place
    fusion.integrate([_region(330, 240, [1, 0.15, 0.05])], _obs(5.0, t=1.0))
    assert len(fusion.instances) == 1 and fusion.instances[0].n == 2 and fusion.instances[0].views == 2
    # two regions of one frame are one view (the camera's image and a wall seen askew, rectified)
    fusion.integrate([_region(320, 240, [1, 0.1, 0]), _region(325, 240, [1, 0.12, 0])], _obs(5.0, t=1.0))
    assert fusion.instances[0].n == 4 and fusion.instances[0].views == 2
    # a different sign: another feature at about the same place
    fusion.integrate([_region(320, 240, [0, 1, 0])], _obs(5.0, t=2.0))
    # and the same feature 6 m further (beyond gamma_d = 3 m)
    fusion.integrate([_region(320, 240, [1, 0.1, 0])], _obs(11.0, t=3.0))
    assert len(fusion.instances) == 3
    inst = max(fusion.instances, key=lambda i: i.n)
    assert inst.centroid == pytest.approx([5.0, -0.08, 0.0], abs=0.2)  # 5 m ahead of the camera
    assert sorted(i.views for i in fusion.instances) == [1, 1, 2]
    # the frames a sign was seen in are counted up to VIEWS_KEPT: a sign read for an hour does not grow the bank
    from sigframe.signage import VIEWS_KEPT, TextInstance

    long_read = TextInstance(9, np.zeros(3), np.ones(3), None, seen_at={float(t) for t in range(VIEWS_KEPT)})
    long_read.absorb(TextInstance(10, np.zeros(3), np.ones(3), None, seen_at={1e6}))
    assert long_read.views == VIEWS_KEPT
    single = REG.build("fusion", "single-view")
    single.integrate([a], _obs(5.0))
    single.integrate([a], _obs(5.0, t=1))
    assert len(single.instances) == 1 and single.instances[0].n == 1


def test_neighbouring_signs_read_apart_stay_apart_and_a_fragment_of_a_sign_joins_it():
    """Two shops' signs side by side pass Eq. 2's feature and distance tests; their confident readings do not
    agree (the scene1 mall: 梨满園 read on its sign joined Kite Bookstore's instance and was taken there)."""
    from sigframe_plugins.fusion import readings_agree

    kite = [("store", 0.999), ("Kite", 0.998), ("Kite Bookstorn", 0.984)]
    assert not readings_agree([("梨满園", 0.976)], kite, 0.5, 0.9)
    assert readings_agree([("Bookstore", 0.95)], kite, 0.5, 0.9)  # a fragment, and a misread of it
    assert readings_agree([("梨满園", 0.6)], kite, 0.5, 0.9)  # an unsure reading splits nothing
    assert readings_agree([("", 0.99)], kite, 0.5, 0.9)
    assert not readings_agree([("No Smoking 禁止吸煙", 0.95)], [("天", 0.997), ("楠天軒", 0.865)], 0.5, 0.9)

    def bank(**params):
        fusion = REG.build("fusion", "ovir3d", **params)
        fusion.integrate([_region(320, 240, [1, 0.1, 0], "Kite Bookstore")], _obs(5.0, t=0.0))
        fusion.integrate([_region(330, 240, [1, 0.15, 0.05], "梨满園")], _obs(5.0, t=1.0))
        fusion.integrate([_region(325, 240, [1, 0.12, 0], "Bookstore")], _obs(5.0, t=2.0))
        return sorted((i.n, sorted(t for t, _ in i.texts)) for i in fusion.instances)

    assert bank() == [(3, ["Bookstore", "Kite Bookstore", "梨满園"])]  # Eq. 2 alone
    assert bank(text_agree_min=0.5) == [(1, ["梨满園"]), (2, ["Bookstore", "Kite Bookstore"])]
    # the bank-wide merge applies the same test
    fusion = REG.build("fusion", "ovir3d", text_agree_min=0.5, merge_every=1)
    fusion.integrate(
        [_region(320, 240, [1, 0.1, 0], "Kite Bookstore"), _region(330, 240, [0, 1, 0], "梨满園")], _obs(5.0)
    )
    fusion._bank[1].feature = fusion._bank[0].feature.copy()  # as if later views had pulled them together
    fusion.integrate([], _obs(5.0, t=1.0))
    assert len(fusion.instances) == 2


def test_nan_or_zero_depth_inside_a_region_is_skipped():
    fusion = REG.build("fusion", "ovir3d")
    assert fusion.integrate([_region(320, 240, [1, 0, 0])], _obs(np.nan)) == []
    assert fusion.integrate([_region(320, 240, [1, 0, 0])], _obs(0.0)) == []
    assert fusion.skipped_no_depth == 2 and fusion.instances == []


def test_a_sign_beyond_the_depth_range_is_not_placed_at_the_nearer_things_in_its_box():
    obs = _obs(np.nan)
    obs.depth[236:240, 300:340] = 12.0  # a pillar's edge: 40 of the inner half's 16 x 41 px have depth
    far = REG.build("fusion", "ovir3d")
    [inst] = far.integrate([_region(320, 240, [1, 0, 0])], obs)
    assert inst.centroid[0] == pytest.approx(12.0, abs=0.1)  # placed at the pillar
    ranged = REG.build("fusion", "ovir3d", min_depth_share=0.5)
    assert ranged.integrate([_region(320, 240, [1, 0, 0])], obs) == [] and ranged.skipped_no_depth == 1
    obs.depth[232:250, 300:342] = 12.0  # the sign's own depth
    assert len(ranged.integrate([_region(320, 240, [1, 0, 0])], obs)) == 1


# ---------------------------------------------------------------- bench


def test_the_zoomed_second_pass_detects_again_where_the_first_left_text_like_area_without_a_box():
    """The first pass found nothing where the probability map says text: that area is cropped with a margin,
    enlarged (<= 3x) and detected again; what the second pass finds comes back in frame pixels."""
    spotter = REG.build("spotter", "ppocr", zoom_regions=2, zoom_side_px=300)
    frame = np.zeros((480, 640, 3), np.uint8)
    prob = np.zeros((480, 640), np.float32)
    prob[200:230, 400:480] = 0.2  # text-like, weak: no box from the first pass
    prob[50:52, 50:52] = 0.2  # too small to zoom
    seen = []

    def detect(rgb):
        seen.append(rgb.shape)
        h, w = rgb.shape[:2]  # the crop: 80 x 30 px + margins, enlarged; its text in the middle
        quad = np.array([[[w * 0.3, h * 0.4], [w * 0.7, h * 0.4], [w * 0.7, h * 0.6], [w * 0.3, h * 0.6]]])
        return quad.astype(np.float32), np.array([0.8], np.float32), None

    spotter._detect = detect
    quads, scores = spotter._zoomed(frame, np.zeros((0, 4, 2), np.float32), prob)
    assert len(seen) == 1 and max(seen[0][:2]) == 300  # one area, enlarged to zoom_side_px
    x0, y0, x1, y1 = quads[0, :, 0].min(), quads[0, :, 1].min(), quads[0, :, 0].max(), quads[0, :, 1].max()
    assert 400 <= x0 < x1 <= 480 and 195 <= y0 < y1 <= 235 and scores.tolist() == [pytest.approx(0.8)]
    covered = np.array([[[395, 195], [485, 195], [485, 235], [395, 235]]], np.float32)  # a box is there already
    assert len(spotter._zoomed(frame, covered, prob)[0]) == 0


def _sign_dataset(folder: Path, texts: list[str], left: int) -> None:
    """A recognition dataset of plain renders of ``texts``, one a frame at x = ``left``, with their boxes, and a
    names.txt of three of them and a CJK name."""
    from PIL import Image

    from sigframe_plugins.generators import _plain_render

    rows = []
    for k, name in enumerate(texts):
        img = _plain_render(name, 48, fg=(250, 250, 250), bg=(30, 60, 90))
        canvas = Image.new("RGB", (640, 480), (200, 200, 200))
        canvas.paste(img, (left, 150))
        canvas.save(folder / f"v{k}.png")
        rows.append([f"v{k}.png", name, left, 150, left + img.size[0], 150 + img.size[1]])
    with (folder / "labels.csv").open("w", newline="") as fh:
        csv.writer(fh).writerows([["file", "text", "x0", "y0", "x1", "y1"], *rows])
    (folder / "names.txt").write_text("Briketenia\nCHIMAC\nCircle K\n梨满園\n", encoding="utf-8")


def test_bench_recall_on_a_dataset_folder(tmp_path, cli):
    _sign_dataset(tmp_path, ["Briketenia", "CHIMAC", "Circle K"], left=100)
    cfg = tmp_path / "font.yaml"
    cfg.write_text("spotter: {name: ppocr}\ngenerator: {name: font}\nrecognizer: {name: retrieval}\n")
    res = cli("bench", "recall", "--dataset", tmp_path, "--config", cfg, "--out", tmp_path / "out")
    assert res.exit_code == 0, res.output
    doc = json.loads((tmp_path / "out" / "results.json").read_text())
    r = doc["recognizers"]["font"]
    assert r["recall@1"] == 1.0 and r["recall@2"] == 1.0 and r["views"] == 3
    assert (tmp_path / "out" / "table.md").read_text().startswith("Recall rates")
    assert (tmp_path / "out" / "recall.png").exists()


def test_bench_recall_open_set_accounting_on_a_hand_made_set(tmp_path, cli):
    """Rows whose text is not in names.txt are shops off the map: recall is over the others, false_accept over
    them. OCR + edit distance at gamma 0.8 reads these plain renders exactly, so the answer is known: every
    landmark found; of the off-map shops only 'Circle X' (edit similarity 6/7 to 'Circle K') is accepted."""
    _sign_dataset(tmp_path, ["Briketenia", "CHIMAC", "Circle K", "Zarkon Tea", "CHIMAC Express", "Circle X"], left=60)
    cfg = tmp_path / "ocr.yaml"
    cfg.write_text("spotter: {name: ppocr}\nrecognizer: {name: ocr-edit, params: {gamma_recall: 0.8}}\n")
    res = cli("bench", "recall", "--dataset", tmp_path, "--config", cfg, "--out", tmp_path / "out")
    assert res.exit_code == 0, res.output
    r = json.loads((tmp_path / "out" / "results.json").read_text())["recognizers"]["ocr"]
    assert (r["views"], r["offmap_views"]) == (3, 3)
    assert r["recall@1"] == 1.0 and r["false_accept"] == pytest.approx(1 / 3) and r["gamma_recall"] == 0.8
    assert "false accept" in (tmp_path / "out" / "table.md").read_text()
    assert (tmp_path / "out" / "open_set.png").exists()


def test_a_protocol_view_with_its_sign_mostly_hidden_is_no_view_of_it():
    from types import SimpleNamespace

    from sigframe.harness.recall import _mostly_unoccluded

    sign = SimpleNamespace(id="sign_S001")
    box = (100.0, 100.0, 200.0, 150.0)  # 5000 px
    seen = SimpleNamespace(visible_signs=lambda: {"sign_S001": 3000})
    hidden = SimpleNamespace(visible_signs=lambda: {"sign_S001": 400, "sign_S002": 9000})
    assert _mostly_unoccluded(seen, sign, box) and not _mostly_unoccluded(hidden, sign, box)
    assert _mostly_unoccluded(SimpleNamespace(), sign, box)  # an environment that cannot say: kept


def test_open_set_rates_and_operating_curve():
    from sigframe.harness.recall import open_set_rates, operating_curve

    views = [
        {"on_map": True, "text": "A", "top": [("A", 0.9), ("B", 0.5)]},
        {"on_map": True, "text": "B", "top": [("A", 0.7), ("B", 0.6)]},
        {"on_map": False, "text": "X", "top": [("A", 0.8)]},
        {"on_map": False, "text": "Y", "top": []},  # nothing detected: rejected
    ]
    r = open_set_rates(views, 0.65)
    assert (r["recall@1"], r["recall@2"], r["false_accept"]) == (0.5, 0.5, 0.5)
    curve = operating_curve(views)
    assert curve[-1][1:] == (0.0, 0.0)  # above every score: nothing accepted
    assert [c[2] for c in curve] == sorted((c[2] for c in curve), reverse=True)  # monotone in the threshold
    assert (0.9, 0.5, 0.0) in curve


def test_bench_recall_bad_dataset(tmp_path, cli):
    (tmp_path / "labels.csv").write_text("file,text\nmissing.png,A\n")
    from conftest import run_sigframe

    proc = run_sigframe("bench", "recall", "--dataset", tmp_path, "--out", tmp_path / "o")
    assert proc.returncode == 2 and "labels.csv:2: missing.png does not exist" in proc.stderr


def test_bench_recall_corrupt_image(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"not an image")
    (tmp_path / "labels.csv").write_text("file,text\nbad.png,A\n")
    from conftest import run_sigframe

    proc = run_sigframe(
        "bench",
        "recall",
        "--dataset",
        tmp_path,
        "--config",
        Path(__file__).resolve().parents[1] / "examples" / "recall" / "ocr-edit.yaml",
        "--out",
        tmp_path / "o",
    )
    assert proc.returncode == 2 and "bad.png: cannot decode dataset image" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_fusion_keeps_small_crops_whatever_the_sign_size():
    from sigframe_plugins.fusion import CROP_MAX_SIDE, thumbnail

    big = np.zeros((300, 1200, 3), np.uint8)
    small = thumbnail(big)
    assert small.shape == (CROP_MAX_SIDE // 4, CROP_MAX_SIDE, 3)
    tiny = np.zeros((20, 90, 3), np.uint8)
    assert thumbnail(tiny) is tiny and thumbnail(None) is None
    # the bank keeps them as JPEG and gives back the image
    from sigframe.signage import TextInstance
    from sigframe_plugins.fusion import encode_crop

    sign = np.zeros((40, 160, 3), np.uint8)
    sign[:, :80] = (200, 30, 30)
    inst = TextInstance(0, np.zeros(3), np.ones(4, np.float32), None, crop_jpeg=encode_crop(sign))
    assert len(inst.crop_jpeg) < sign.nbytes / 4
    assert inst.crop.shape == sign.shape and np.abs(inst.crop.astype(int) - sign).mean() < 3
    assert inst.evidence().crop.shape == sign.shape and encode_crop(None) is None
