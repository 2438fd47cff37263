"""Open-set recognition: background names, the calibrated score, rejection of shops that are not on the map."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from PIL import Image

from sigframe import default_registry
from sigframe.errors import InputError
from sigframe.signage import TextEvidence, fold_name
from sigframe_plugins.recognizers.open_set import (
    BACKGROUND_FILE,
    Calibration,
    background_names,
    camera_like,
    confident_disagreement,
    fit_calibration,
    fragment_hold,
    read_names_file,
)

REG = default_registry()


def test_the_background_list_is_multilingual_and_never_a_simulated_worlds_name():
    from sigframe_plugins.environments.sim_mall.names import name_pool

    names = read_names_file(BACKGROUND_FILE)
    assert len(names) >= 300
    assert any(any(ord(c) > 0x2E80 for c in n) for n in names) and any(n.isascii() for n in names)
    pool = name_pool()
    world = {fold_name(n) for n in pool["cjk"] + pool["latin"]}
    assert not world & {fold_name(n) for n in names}


def test_background_names_leave_out_names_close_to_the_map():
    picked = background_names(BACKGROUND_FILE, 10_000, exclude=["Amber Books", "金福書局"])
    assert "Amber Books" not in picked and "Amber Book" not in picked and "金福書局" not in picked
    assert background_names(BACKGROUND_FILE, 5, [], seed=1) == background_names(BACKGROUND_FILE, 5, [], seed=1)


def test_a_background_list_file_that_is_empty_or_unreadable_is_refused(tmp_path):
    (tmp_path / "bg.txt").write_text("# only a comment\n\n", encoding="utf-8")
    with pytest.raises(InputError, match="no background names"):
        read_names_file(tmp_path / "bg.txt")
    with pytest.raises(InputError, match="cannot read"):
        read_names_file(tmp_path / "missing.txt")


class _FakeRenders:
    """A generator and a spotter for calibration fits without models: a render is a flat image, and the
    spotter reads it as the name last rendered, at confidence 1."""

    def __init__(self) -> None:
        self.rendered: list[str] = []

    def render(self, name: str) -> list[np.ndarray]:
        self.rendered.append(name)
        return [np.full((20, 60, 3), len(self.rendered) % 255, np.uint8)]

    def describe(self, img: np.ndarray) -> TextEvidence:
        return TextEvidence(np.zeros(2), None, ((self.rendered[-1], 1.0),))


def test_calibration_is_fitted_on_generated_names_only_and_is_monotone():
    """A fake spotter whose evidence is the name itself: the fit sees only names of the list it is given (and
    hard negatives made from them), and the probability rises with the score, the margin and the similarity."""
    listed = [f"Name {k}" for k in range(80)]
    fake = _FakeRenders()

    def make_scorer(on_map, background):
        assert not set(on_map) & set(background)

        def features(evidence):
            query = evidence.texts[0][0]
            rng = np.random.default_rng(zlib.crc32(query.encode()))
            out = {}
            for n in on_map:  # the right name scores high, a hard negative (its chain) fairly high, others low
                s = 0.9 if n == query else 0.7 if query.startswith(n) else rng.uniform(0.1, 0.6)
                out[n] = (s, s - 0.5, 1.0 if n == query else 0.4)
            return out

        return features

    cal = fit_calibration(make_scorer, fake.describe, fake.render, listed, background_count=10)
    made = {n for n in fake.rendered if n not in listed}
    assert all(any(n.startswith(m) for m in listed) or any(ord(c) > 0x2E80 for c in n) for n in made)
    assert min(cal.weights[1:]) >= 0 and cal.samples > 0
    grid = np.linspace(0, 1, 11)
    for i in range(3):
        probs = [cal.probability(*[g if j == i else 0.5 for j in range(3)]) for g in grid]
        assert probs == sorted(probs)
    assert cal.probability(0.9, 0.4, 1.0) > 0.5 > cal.probability(0.7, 0.2, 0.4)


def test_the_surplus_is_the_share_of_the_reading_beyond_a_name_it_holds():
    from sigframe_plugins.recognizers import surplus_text

    def read(*texts):
        return TextEvidence(np.zeros(2), None, tuple((t, 1.0) for t in texts))

    assert surplus_text(read("Zara Home"), "Zara") == pytest.approx(0.5)  # spaces and case aside: 4 of 8
    assert surplus_text(read("ZARA"), "Zara") == 0.0
    assert surplus_text(read("Zaro"), "Zara") == 0.0  # a misread is no surplus
    assert surplus_text(read("Za"), "Zara") == 0.0  # nor a reading cut short
    assert surplus_text(read("潮潮譚田"), "潮譚田") == 0.0  # nor a glyph read twice
    assert surplus_text(read("Tratt"), "Tratt") == 0.0
    assert surplus_text(read("楠天軒"), "楠天") == pytest.approx(1 / 3)
    assert surplus_text(read("Zara Home", "Zara"), "Zara") == pytest.approx(0.25)  # the readings' mean
    weighted = TextEvidence(np.zeros(2), None, (("Zara Home", 0.9), ("Zara", 0.1)))
    assert surplus_text(weighted, "Zara") == pytest.approx(0.45)
    assert surplus_text(read("Caféxyz"), "Cafe") == pytest.approx(3 / 7)  # accents aside
    assert surplus_text(read("Bamboo Kitchen"), "Bam") == pytest.approx(9 / 12)  # "bambokitchen"
    assert surplus_text(read(), "Zara") == 0.0
    # An episode's fused instances of the sign 楠天軒 (scene2 mall, start 1, seed 2, at 303 s and 318 s):
    # the fragments, "天所" (the name's length, not it) and "No Smoking 禁止吸煙" (another sign's text merged
    # in) show nothing beyond the name; the misreads that hold half of it count half
    texts = (("天", 0.997), ("楠天軒", 0.865), ("精天轩", 0.864), ("天所", 0.640), ("州天桥", 0.605))
    surplus = (0.865 / 3 + (0.864 + 0.605) / 2 / 6) / (0.865 + (0.864 + 0.605) / 2)
    assert surplus_text(TextEvidence(np.zeros(2), None, texts), "楠天") == pytest.approx(surplus)
    assert surplus > 0.2
    texts = (("楠", 1.0), ("楠天軒", 1.0), ("天", 0.997), ("楠", 0.980), ("No Smoking 禁止吸煙", 0.973))
    assert surplus_text(TextEvidence(np.zeros(2), None, texts), "楠天") == pytest.approx(1 / 3)
    # the landmark's own sign, read whole and in fragments, has none
    own = TextEvidence(np.zeros(2), None, (("楠天", 0.9), ("天", 0.99), ("楠", 0.9), ("楠夭", 0.8)))
    assert surplus_text(own, "楠天") == 0.0


def test_a_cached_calibration_with_negative_weights_is_refused():
    with pytest.raises(ValueError, match="non-negative"):
        Calibration.from_json({"weights": [0.0, -1.0, 1.0, 1.0], "version": 2}, "x.json")
    with pytest.raises(ValueError, match="non-positive"):  # a disagreement that would raise the probability
        Calibration.from_json({"weights": [0.0, 1.0, 1.0, 1.0, 0.5], "version": 2}, "x.json")
    with pytest.raises(ValueError, match="not a calibration"):
        Calibration.from_json({"weights": [0.0, 1.0, 1.0], "version": 2}, "x.json")
    assert Calibration.from_json({"weights": [0.0, 1.0, 1.0, 1.0, -2.0], "version": 2}, "x.json").weights[4] == -2.0


def test_the_disagreement_is_how_surely_the_closest_reading_says_another_name():
    assert confident_disagreement([("居仔", 1.0)], "鳳仔") == pytest.approx(0.5)
    assert confident_disagreement([("居仔", 0.3)], "鳳仔") == pytest.approx(0.15)  # a doubtful reading says less
    assert confident_disagreement([("鳳仔", 0.6), ("居仔", 1.0)], "鳳仔") == 0.0  # one reading of the name will do
    assert confident_disagreement([("HARBOUR  mair", 0.9)], "Harbour Mair") == 0.0  # case and spaces aside
    assert confident_disagreement([("Harbour Meaza", 1.0), ("H Ha", 0.99)], "Harbour Mair") == pytest.approx(
        1 - 9 / 12  # the closest reading ("harbourmeaza" against "harbourmair": 3 edits in 12), not the fragment
    )
    assert confident_disagreement([("居仔", 0.4), ("居仔", 0.9)], "鳳仔") == pytest.approx(0.45)  # ties: the surer
    assert confident_disagreement([], "鳳仔") == 0.0  # no reading says nothing


def test_a_fragment_of_the_name_read_alone_says_nothing_against_it():
    assert fragment_hold("川", "川濃") == 1.0  # the second glyph lost: edit similarity 0.5
    assert confident_disagreement([("川", 0.98), ("川", 0.9)], "川濃") == 0.0
    assert fragment_hold("Circle", "Circle K") == fragment_hold("Harbour Mai", "Harbour Mair") == 1.0
    assert fragment_hold("樂膳坊", "樂膳坊茶餐廳") == 1.0 and fragment_hold("樂脂坊", "樂膳坊茶餐廳") == 0.0  # 1 in 3
    # as long as the name or longer is no fragment: "楠天軒" is another shop than 楠天
    assert fragment_hold("楠天軒", "楠天") == fragment_hold("特天", "楠天") == 0.0
    assert confident_disagreement([("特天", 0.7)], "楠天") == pytest.approx(0.35)
    # a short reading the name does not hold still disagrees: "州" is no part of 川濃
    assert fragment_hold("州", "川濃") == fragment_hold("H Ha", "Harbour Mair") == 0.0
    assert confident_disagreement([("州", 0.8)], "川濃") == pytest.approx(0.8)
    # junk beside a lone fragment says nothing either: 鳳仔's own sign, read "仔", "于", "DF" (procedural-a)
    assert confident_disagreement([("仔", 0.89), ("于", 0.64), ("DF", 0.54)], "鳳仔") == 0.0
    # a piece of a longer reading is no fragment of the name: 居仔 is not 鳳仔, nor 品崇 廚品
    assert confident_disagreement([("居仔", 1.0), ("仔", 0.9)], "鳳仔") == pytest.approx(0.5)
    assert confident_disagreement([("品崇", 1.0), ("品", 0.9)], "廚品") == pytest.approx(0.45)


def test_a_calibration_with_the_disagreement_falls_as_the_reading_says_another_name():
    """Hard negatives read confidently as themselves: the fit weighs the disagreement <= 0, and a reading of
    another name lowers the probability that a match with the same score and margin is right."""
    listed = [f"Name {k}" for k in range(80)]

    def make_scorer(on_map, background):
        def features(evidence):
            query = evidence.texts[0][0]
            rng = np.random.default_rng(zlib.crc32(query.encode()))
            out = {}
            for n in on_map:  # a hard negative looks as much like its landmark as the landmark's own sign
                s = 0.9 if n == query or query.startswith(n) else rng.uniform(0.1, 0.6)
                out[n] = (s, s - 0.5, 0.8 if s == 0.9 else 0.3, confident_disagreement(evidence.texts, n))
            return out

        return features

    fake = _FakeRenders()
    cal = fit_calibration(make_scorer, fake.describe, fake.render, listed, background_count=10)
    assert len(cal.weights) == 5 and min(cal.weights[1:4]) >= 0 and cal.weights[4] < 0
    # fitted after the others, with them held: they are the fit without it, so it can only lower a probability
    fake = _FakeRenders()
    without = fit_calibration(
        lambda on, bg: lambda ev: {n: f[:3] for n, f in make_scorer(on, bg)(ev).items()},
        fake.describe,
        fake.render,
        listed,
        background_count=10,
    )
    assert cal.weights[:4] == pytest.approx(without.weights, rel=1e-2, abs=1e-3)
    probs = [cal.probability(0.9, 0.4, 0.8, d) for d in np.linspace(0, 1, 11)]
    assert probs == sorted(probs, reverse=True)
    with pytest.raises(ValueError, match="4 features got 3"):
        cal.probability(0.9, 0.4, 0.8)


def test_camera_like_queries_are_small_and_keep_colour():
    img = np.full((64, 300, 3), 200, np.uint8)
    img[20:44, 20:280] = 20
    q = camera_like(img, np.random.default_rng(0))
    assert q.ndim == 3 and q.shape[2] == 3 and q.shape[0] < 64 * 2


def _sign(text: str) -> np.ndarray:
    from sigframe_plugins.generators import _plain_render

    sign = _plain_render(text, 40, fg=(245, 245, 240), bg=(120, 30, 40))
    canvas = Image.new("RGB", (640, 480), (190, 190, 185))
    canvas.paste(sign, (80, 140))
    return np.asarray(canvas)


@pytest.fixture(scope="module")
def spotter():
    return REG.build("spotter", "ppocr")


def _recognise(spotter, names, image, **params):
    recognizer = REG.build("recognizer", "retrieval", evidence="visual+chars", **params)
    recognizer.prepare(names, spotter, REG.build("generator", "font"))
    regions = spotter.spot(image)
    return recognizer.recognise(TextEvidence.of(max(regions, key=lambda r: r.area)))


def test_a_sign_that_looks_like_a_background_name_is_not_taken_for_a_landmark(spotter):
    landmarks = ["Briketenia", "CHIMAC", "Circle K", "Harbour Mair"]
    sign = _sign("Amber Books")  # a name of the background list, on no map
    assert _recognise(spotter, landmarks, sign, gamma_recall=0.0) is not None  # the closed set takes something
    assert _recognise(spotter, landmarks, sign, gamma_recall=0.0, background=5000) is None


def test_an_off_map_sign_is_rejected_and_the_same_sign_accepted_when_its_name_is_on_the_map(spotter):
    landmarks = ["Briketenia", "CHIMAC", "Circle K", "Harbour Mair"]
    sign = _sign("Harbour Mair Express")  # a hard negative: the same chain, another shop
    closed = _recognise(spotter, landmarks, sign, gamma_recall=0.65)
    assert closed is not None and closed.name == "Harbour Mair"  # the closed set takes it for the landmark
    calibrated = {"calibrated": True, "gamma_recall": 0.5}
    assert _recognise(spotter, landmarks, sign, **calibrated) is None
    on_map = _recognise(spotter, [*landmarks, "Harbour Mair Express"], sign, **calibrated)
    assert on_map is not None and on_map.name == "Harbour Mair Express" and on_map.score >= 0.5


def test_a_sign_that_reads_a_landmark_whole_with_more_text_is_rejected_with_surplus_max(spotter):
    landmarks = ["Briketenia", "CHIMAC", "Circle K", "Harbour Mair"]
    sign = _sign("Harbour Mair Express")  # read whole: 7 of 18 characters beyond the landmark's name
    closed = _recognise(spotter, landmarks, sign, gamma_recall=0.65)
    assert closed is not None and closed.name == "Harbour Mair"
    assert _recognise(spotter, landmarks, sign, gamma_recall=0.65, surplus_max=0.2) is None
    own = _recognise(spotter, landmarks, _sign("Harbour Mair"), gamma_recall=0.65, surplus_max=0.2)
    assert own is not None and own.name == "Harbour Mair"  # the landmark's own sign has nothing beyond it


def test_a_sign_read_surely_as_another_name_is_rejected_with_the_disagreement(spotter):
    """procedural-b, start 0, seed 1 (-bend): the off-map shops Harbour Meaza and Stos House, read whole, were
    taken for the landmarks Harbour Seaxcear and Vusmon House at 0.507 and 0.509. Weighing the reading's
    disagreement rejects them, and the landmarks' own signs are still taken."""
    calibrated = {"calibrated": True, "gamma_recall": 0.5}
    for off_map, landmark in [("Harbour Meaza", "Harbour Seaxcear"), ("Stos House", "Vusmon House")]:
        landmarks = [landmark, "Briketenia", "CHIMAC", "Circle K"]
        taken = _recognise(spotter, landmarks, _sign(off_map), **calibrated)
        assert taken is not None and taken.name == landmark
        assert _recognise(spotter, landmarks, _sign(off_map), **calibrated, reading_disagreement=True) is None
        own = _recognise(spotter, landmarks, _sign(landmark), **calibrated, reading_disagreement=True)
        assert own is not None and own.name == landmark and own.score >= 0.9
