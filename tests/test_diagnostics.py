"""The diagnostic scripts of benchmarks/ that trace an episode: their pictures and their errors on bad input."""

from __future__ import annotations

import sys

import pytest
from conftest import REPO

from sigframe.errors import InputError

sys.path.insert(0, str(REPO / "benchmarks"))
import map_probe  # a script beside the benchmarks, not a package

SCENE1 = str(REPO / "examples" / "open-world" / "scene1-mall.yaml")


def test_the_map_probe_draws_the_robots_map_round_a_landmark_at_each_time_asked(tmp_path):
    written = map_probe.probe([SCENE1, "--name", "Briketenia", "--at", "2", "4", "--out", str(tmp_path)])
    drawn_at = [float(p.stem.removeprefix("map-")) for p in written]  # the first step at or after each time
    assert len(drawn_at) == 2 and 2 <= drawn_at[0] < 4 <= drawn_at[1] < 6
    assert all(p.stat().st_size > 10_000 for p in written)


def test_the_map_probe_names_what_is_wrong_with_its_input(tmp_path):
    with pytest.raises(InputError, match=r"no landmark .* \(it has: .*Briketenia"):
        map_probe.probe([SCENE1, "--name", "Nowhere", "--at", "2", "--out", str(tmp_path)])
    with pytest.raises(InputError, match="--at: times must be >= 0 s"):
        map_probe.probe([SCENE1, "--name", "Briketenia", "--at", "-1", "--out", str(tmp_path)])
