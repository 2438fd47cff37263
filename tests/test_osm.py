"""OpenStreetMap indoor GeoJSON as venue maps."""

from __future__ import annotations

import json

import pytest

from sigframe.errors import VenueMapError
from sigframe.venue.osm import available_levels, parse_levels, read_indoor_level, venue_from_indoor_level


def read(path, level):
    return venue_from_indoor_level(read_indoor_level(path, level))


def test_caserne_level0_has_33_named_shops(venues):
    venue = read(venues / "caserne.geojson", "0")
    assert len(venue.landmarks) == 33
    names = set(venue.names)
    assert {"H&M", "Monoprix", "Subway", "Tape à l'œil"} <= names  # "0;1" rooms count on level 0
    assert "Poste Incendie" not in names  # a named room that is a fire hose, not a shop
    assert venue.frame == "metric" and "OpenStreetMap" in venue.attribution
    # the centre of Grenoble's Caserne de Bonne is a few hundred metres across
    xs = [lm.position[0] for lm in venue.landmarks]
    assert 150 < max(xs) - min(xs) < 400
    assert all(lm.footprint for lm in venue.landmarks)


def test_grand_place_level1(venues):
    venue = read(venues / "grand-place.geojson", 1)
    assert len(venue.landmarks) == 97
    # two rooms share a name: ids stay unique, names are the candidate set
    assert len(set(lm.id for lm in venue.landmarks)) == 97
    assert len(venue.names) == 96


def test_centroid_is_metric_and_inside_room(venues):
    level = read_indoor_level(venues / "caserne.geojson", 0)
    shop = next(f for f in level.shops() if f.name == "Monoprix")
    venue = venue_from_indoor_level(level)
    lm = next(m for m in venue.landmarks if m.name == "Monoprix")
    from shapely.geometry import Point

    assert shop.geometry.contains(Point(lm.position))
    assert shop.geometry.area > 100  # a supermarket, in m^2


def test_level_that_does_not_exist(venues):
    with pytest.raises(VenueMapError, match=r"level 7 does not exist; levels: -1, 0, 1"):
        read_indoor_level(venues / "caserne.geojson", "7")
    with pytest.raises(VenueMapError, match="is not a number"):
        read_indoor_level(venues / "caserne.geojson", "ground")
    assert available_levels(venues / "grand-place.geojson") == [0.0, 1.0]


def _fc(features):
    return {"type": "FeatureCollection", "features": features}


def _room(props, coords=((0, 0), (0.0002, 0), (0.0002, 0.0002), (0, 0.0002), (0, 0))):
    return {
        "type": "Feature",
        "properties": props,
        "geometry": {"type": "Polygon", "coordinates": [[list(c) for c in coords]]},
    }


def test_geojson_with_no_named_rooms(tmp_path):
    path = tmp_path / "anon.geojson"
    path.write_text(
        json.dumps(
            _fc([_room({"indoor": "room", "level": "0"}), _room({"indoor": "room", "level": "0", "name": "Toilets"})])
        )
    )
    with pytest.raises(VenueMapError, match=r"level 0 has no named shop rooms \(2 rooms, 1 named"):
        read(path, 0)


@pytest.mark.parametrize(
    "content, needle",
    [
        ("{not json", "malformed JSON"),
        (json.dumps({"type": "Feature"}), "not a GeoJSON FeatureCollection"),
        (json.dumps({"type": "FeatureCollection"}), "has no 'features' list"),
        (json.dumps(_fc([_room({"name": "A"})])), "no indoor polygons with a level tag"),
    ],
)
def test_bad_geojson(tmp_path, content, needle):
    path = tmp_path / "bad.geojson"
    path.write_text(content)
    with pytest.raises(VenueMapError, match=needle):
        read(path, 0)


def test_degenerate_and_tiny_rooms_are_skipped(tmp_path, caplog):
    bowtie = ((0, 0), (0.0002, 0.0002), (0.0002, 0), (0, 0.0002), (0, 0))  # self-intersecting
    tiny = ((0, 0), (0.000001, 0), (0.000001, 0.000001), (0, 0))
    path = tmp_path / "odd.geojson"
    path.write_text(
        json.dumps(
            _fc(
                [
                    _room({"indoor": "room", "level": "0", "name": "Bowtie", "shop": "gift"}, bowtie),
                    _room({"indoor": "room", "level": "0", "name": "Speck", "shop": "gift"}, tiny),
                    _room({"indoor": "room", "level": "0", "name": "Fine", "shop": "gift"}),
                ]
            )
        )
    )
    venue = read(path, 0)
    assert sorted(venue.names) == ["Bowtie", "Fine"]  # repaired by make_valid
    assert "Speck" not in venue.names and "skipped" in caplog.text


@pytest.mark.parametrize(
    "tag, levels",
    [
        ("0", {0}),
        ("0;1", {0, 1}),
        ("-1;0", {-1, 0}),
        ("0-2", {0, 1, 2}),
        ("-2--1", {-2, -1}),
        ("0.5", {0.5}),
        (None, set()),
        ("roof", set()),
    ],
)
def test_parse_levels(tag, levels):
    assert parse_levels(tag) == {float(v) for v in levels}
