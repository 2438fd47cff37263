"""Reading the paper's real venue maps (Google My Maps screenshots) with PP-OCRv6."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from sigframe.errors import InputError, VenueMapError
from sigframe.venue.image_map import ImageMapOptions, parse_venue_image
from sigframe.venue.model import VenueMap

VENUES = Path(__file__).resolve().parents[1] / "examples" / "venues"

# Pin tips read by eye off the images (pixels, y down).
SCENE2_PINS = {
    "泰潮": (449, 143),
    "CHIMAC": (294, 209),
    "Circle K": (1003, 524),
    "樂膳": (1620, 571),
    "川濃": (1438, 643),
    "大快活": (749, 862),
    "譚仔": (1174, 869),
    "楠天": (1299, 966),
    "華御結": (717, 1095),
}
SCENE1_PINS = {"梨满園": (378, 271), "Briketenia": (432, 300), "i.teeea": (565, 281), "三木屋": (653, 318)}


@pytest.fixture(scope="module")
def scene2():
    return parse_venue_image(VENUES / "scene2.png")


def test_scene2_gives_all_nine_names_at_their_pins(scene2):
    got = {lm.name: lm.position for lm in scene2.landmarks}
    assert set(got) == set(SCENE2_PINS)
    for name, tip in SCENE2_PINS.items():
        assert math.dist(got[name], tip) < 10, (name, got[name], tip)
    # 川濃's label is printed left of its pin: the nearest pin to the label's
    # centre is the right answer only by assignment, not by naive nearest-pin.
    chuan = next(lm for lm in scene2.landmarks if lm.name == "川濃")
    assert chuan.label_box[2] < chuan.position[0]
    assert scene2.frame == "image" and scene2.image_size == (1790, 1198)


def test_scene1_gives_four_names_including_overlapping_pins(venues):
    venue = parse_venue_image(venues / "scene1.jpg")
    got = {lm.name: lm.position for lm in venue.landmarks}
    assert set(got) == set(SCENE1_PINS)
    for name, tip in SCENE1_PINS.items():
        assert math.dist(got[name], tip) < 10, (name, got[name], tip)


def test_without_pins_names_sit_at_label_centres(venues):
    venue = parse_venue_image(venues / "scene1.jpg", ImageMapOptions(pins=False))
    bri = next(lm for lm in venue.landmarks if lm.name == "Briketenia")
    x0, y0, x1, y1 = bri.label_box
    assert bri.position == pytest.approx(((x0 + x1) / 2, (y0 + y1) / 2), abs=2)


def test_non_landmark_text_is_dropped(tmp_path, venues):
    img = cv2.imread(str(venues / "scene1.jpg"))
    # map UI text and a number far from any pin, as on a web-map screenshot
    cv2.putText(img, "Google", (20, 450), cv2.FONT_HERSHEY_SIMPLEX, 1.2, (60, 60, 60), 3)
    cv2.putText(img, "2024", (760, 440), cv2.FONT_HERSHEY_SIMPLEX, 1.2, (60, 60, 60), 3)
    cv2.putText(img, "Toilets", (20, 60), cv2.FONT_HERSHEY_SIMPLEX, 1.2, (60, 60, 60), 3)
    path = tmp_path / "ui.png"
    cv2.imwrite(str(path), img)
    venue = parse_venue_image(path)
    assert set(venue.names) == set(SCENE1_PINS)
    dropped = " ".join(venue.meta["dropped_text"])
    assert "map UI text" in dropped and "no letters" in dropped and "no map pin" in dropped


def test_unreadable_and_empty_images(tmp_path):
    empty = tmp_path / "empty.png"
    empty.write_bytes(b"")
    with pytest.raises(InputError, match="empty.png: venue-map image file is empty"):
        parse_venue_image(empty)
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"this is not a png at all")
    with pytest.raises(InputError, match="junk.png: cannot decode venue-map image"):
        parse_venue_image(junk)
    with pytest.raises(InputError, match="no such venue-map image file"):
        parse_venue_image(tmp_path / "missing.png")


def test_map_with_no_names(tmp_path):
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((400, 600, 3), 240, np.uint8))
    with pytest.raises(VenueMapError, match="blank.png: no text found on the map"):
        parse_venue_image(blank)
    numbers = tmp_path / "numbers.png"
    img = np.full((300, 600, 3), 240, np.uint8)
    cv2.putText(img, "12345", (60, 160), cv2.FONT_HERSHEY_SIMPLEX, 2.5, (20, 20, 20), 5)
    cv2.imwrite(str(numbers), img)
    with pytest.raises(VenueMapError, match=r"numbers.png: no landmark names found \(text dropped: '12345'"):
        parse_venue_image(numbers)


def test_venue_json_round_trip(tmp_path, scene2):
    path = tmp_path / "venue.json"
    scene2.write_json(path, extra={"topology": {"route": []}})
    back = VenueMap.read_json(path)
    assert [(lm.id, lm.name, lm.position) for lm in back.landmarks] == [
        (lm.id, lm.name, lm.position) for lm in scene2.landmarks
    ]
    assert back.image_size == scene2.image_size and back.frame == "image"


@pytest.mark.parametrize(
    "text, needle",
    [
        ("{", "malformed JSON"),
        ('{"landmarks": []}', "landmarks: List should have at least 1 item"),
        ('{"landmarks": [{"name": "A", "x": 1}]}', "landmarks.0.y: Field required"),
        ('{"landmarks": [{"name": "A", "x": "NaN", "y": 1}]}', "landmarks.0.x: Input should be a finite number"),
        ('{"landmarks": [{"name": "  ", "x": 1, "y": 1}]}', "name is blank"),
        ('{"format": "other/2", "landmarks": [{"name": "A", "x": 1, "y": 1}]}', "unsupported format"),
        (
            '{"landmarks": [{"id": "a", "name": "A", "x": 1, "y": 1}, {"id": "a", "name": "B", "x": 2, "y": 1}]}',
            "duplicate landmark ids: a",
        ),
    ],
)
def test_bad_venue_json(tmp_path, text, needle):
    path = tmp_path / "v.json"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(VenueMapError, match=needle):
        VenueMap.read_json(path)
