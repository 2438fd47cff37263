from __future__ import annotations

from pathlib import Path

import pytest

from sigframe import Kind
from sigframe.config import apply_overrides, load_config
from sigframe.errors import ConfigError

GOOD = """\
venue:
  name: image
  params:
    path: examples/venues/scene2.png
    min_score: 0.7
route:
  name: tsp
  params: {gamma_map: 120}
run:
  seed: 3
  max_sim_time_s: 300
"""


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "cfg.yaml"
    p.write_text(text, encoding="utf-8")
    return p


def test_valid_config_resolves_to_typed_components(tmp_path):
    cfg = load_config(write(tmp_path, GOOD))
    venue = cfg.component(Kind.VENUE)
    assert venue.info.name == "image"
    assert venue.params.min_score == 0.7
    assert venue.params.max_label_distance == 3.0  # default filled in
    assert cfg.component("route").params.gamma_map == 120
    assert cfg.run.seed == 3 and cfg.run.max_sim_time_s == 300
    assert "gamma_map: 120.0" in cfg.to_yaml()


def test_overrides_take_dotted_keys_and_yaml_values(tmp_path):
    cfg = load_config(
        write(tmp_path, GOOD),
        ["route.params.gamma_map=90", "run.seed=7", "route.params.start=CHIMAC"],
    )
    assert cfg.component("route").params.gamma_map == 90.0
    assert cfg.component("route").params.start == "CHIMAC"
    assert cfg.run.seed == 7


def test_override_can_switch_the_plugin(tmp_path):
    cfg = load_config(write(tmp_path, GOOD), ["venue.name=json", "venue.params={path: v.json}"])
    assert cfg.component("venue").info.name == "json"


@pytest.mark.parametrize(
    "override, needle",
    [
        ("novalue", "expected dotted.key=value"),
        ("a..b=1", "empty component"),
        ("route.params.gamma_map.x=1", "is a float, not a section"),
    ],
)
def test_bad_overrides(tmp_path, override, needle):
    with pytest.raises(ConfigError, match=needle):
        load_config(write(tmp_path, GOOD.replace("{gamma_map: 120}", "{gamma_map: 1.5}")), [override])


def test_override_errors_name_the_override(tmp_path):
    with pytest.raises(ConfigError) as err:
        load_config(write(tmp_path, GOOD), ["route.params.gamma_map=wide"])
    assert str(err.value).startswith("--set route.params.gamma_map: route.params.gamma_map:")
    assert "'wide'" in str(err.value)


def test_malformed_yaml_names_the_line(tmp_path):
    p = write(tmp_path, "venue:\n  name: image\n  params: {path: [a\nrun: {}\n")
    with pytest.raises(ConfigError) as err:
        load_config(p)
    msg = str(err.value)
    assert msg.startswith(f"{p}:") and "malformed YAML" in msg
    assert len(msg.splitlines()) == 1


@pytest.mark.parametrize(
    "text, needle",
    [
        ("", "config is empty"),
        ("- a\n- b\n", "must be a mapping of sections"),
    ],
)
def test_not_a_config(tmp_path, text, needle):
    with pytest.raises(ConfigError, match=needle):
        load_config(write(tmp_path, text))


def test_missing_file():
    with pytest.raises(ConfigError, match="no such config file"):
        load_config("does/not/exist.yaml")


def test_unknown_plugin_lists_registered_and_closest(tmp_path):
    p = write(tmp_path, GOOD.replace("name: tsp", "name: tps"))
    with pytest.raises(ConfigError) as err:
        load_config(p)
    msg = str(err.value)
    assert msg.startswith(f"{p}:7: route.name: unknown route 'tps'")
    assert "registered routes: tsp" in msg and "did you mean 'tsp'?" in msg


def test_wrong_param_type_names_file_line_and_path(tmp_path):
    p = write(tmp_path, GOOD.replace("min_score: 0.7", "min_score: high"))
    with pytest.raises(ConfigError) as err:
        load_config(p)
    msg = str(err.value)
    assert msg.startswith(f"{p}:5: venue.params.min_score: Input should be a valid number")
    assert "(got 'high')" in msg


def test_extra_param_lists_allowed(tmp_path):
    p = write(tmp_path, GOOD.replace("{gamma_map: 120}", "{gamma_map: 120, gama: 1}"))
    with pytest.raises(ConfigError) as err:
        load_config(p)
    msg = str(err.value)
    assert "route.params.gama: unknown key; allowed: gamma_map, start" in msg


def test_missing_required_param_and_unknown_section_reported_together(tmp_path):
    p = write(tmp_path, "venue: {name: image}\nrun: {seed: 1, speed: 2}\nplaner: {name: x}\n")
    with pytest.raises(ConfigError) as err:
        load_config(p)
    lines = str(err.value).splitlines()
    assert any("run.speed: unknown key; allowed: seed, max_sim_time_s, out_dir" in line for line in lines)
    assert any(line.startswith(f"{p}:3: planer: unknown key") and "planner" in line for line in lines)


def test_required_param_missing(tmp_path):
    p = write(tmp_path, "venue: {name: image}\n")
    with pytest.raises(ConfigError, match=r"venue.params.path: required but missing"):
        load_config(p)


def test_run_section_is_validated(tmp_path):
    p = write(tmp_path, "run: {max_sim_time_s: -5}\n")
    with pytest.raises(ConfigError, match=r"run.max_sim_time_s: Input should be greater than 0"):
        load_config(p)


def test_missing_section_error_says_what_is_needed(tmp_path):
    cfg = load_config(write(tmp_path, "run: {seed: 1}\n"))
    with pytest.raises(ConfigError, match="planner: section missing"):
        cfg.component("planner")


def test_apply_overrides_does_not_mutate_input():
    data = {"run": {"seed": 1}}
    out = apply_overrides(data, ["run.seed=2", "planner.params.beta=3"])
    assert data == {"run": {"seed": 1}}
    assert out == {"run": {"seed": 2}, "planner": {"params": {"beta": 3}}}


def test_base_config_is_merged_under_the_file(tmp_path):
    write(tmp_path, GOOD)
    child = tmp_path / "sub" / "child.yaml"
    child.parent.mkdir()
    child.write_text("base: ../cfg.yaml\nroute:\n  params: {gamma_map: 60}\nrun: {seed: 5}\n", encoding="utf-8")
    cfg = load_config(child)
    assert cfg.component("route").params.gamma_map == 60
    assert cfg.run.seed == 5 and cfg.run.max_sim_time_s == 300  # the rest comes from the base
    assert cfg.component("venue").params.min_score == 0.7
    # naming another plugin replaces the section: the base's params belonged to the old one
    child.write_text("base: ../cfg.yaml\nvenue: {name: json, params: {path: v.json}}\n", encoding="utf-8")
    assert load_config(child).component("venue").info.name == "json"
    # errors in either file name that file and line
    child.write_text("base: ../cfg.yaml\nroute:\n  params: {gamma_mep: 60}\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"child.yaml:3: route.params.gamma_mep: unknown key"):
        load_config(child)
    (tmp_path / "cfg.yaml").write_text(GOOD.replace("min_score: 0.7", "min_score: high"), encoding="utf-8")
    with pytest.raises(ConfigError, match=r"cfg.yaml:5: venue.params.min_score"):
        load_config(child)


@pytest.mark.parametrize(
    "text, needle",
    [
        ("base: nowhere.yaml\n", "nowhere.yaml: no such config file"),
        ("base: [a.yaml]\n", "base: must be a path"),
        ("base: cfg.yaml\n", "`base` chain loops back"),
    ],
)
def test_bad_base(tmp_path, text, needle):
    with pytest.raises(ConfigError, match=needle.replace("[", r"\[")):
        load_config(write(tmp_path, text))
