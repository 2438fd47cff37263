from __future__ import annotations

import types

import pytest
from pydantic import BaseModel, Field

from sigframe import Component, Kind, Params, build_registry, hookimpl
from sigframe.errors import PluginError
from sigframe.registry import ComponentRegistry


class GoodRecognizer(Component):
    """A test recognizer (no paper section)."""

    kind = Kind.RECOGNIZER
    name = "good"

    class Params(Params):
        gamma_recall: float = Field(0.3, description="threshold")


def test_builtin_plugins_register_through_entry_points():
    registry = build_registry()
    assert registry.load_failures == []
    assert registry.names(Kind.VENUE) == ["image", "json", "osm-indoor"]
    assert registry.names(Kind.ROUTE) == ["tsp"]
    info = registry.get("route", "tsp")
    assert info.plugin.endswith(":routes")  # loaded from the `sigframe` entry-point group
    gamma = {p["name"]: p for p in info.params_schema()}["gamma_map"]
    assert gamma["default"] == 150.0  # Table I


def test_no_placeholder_components_are_registered():
    # every registered class implements its kind's whole interface
    import inspect

    registry = build_registry()
    for info in registry:
        assert not inspect.isabstract(info.cls), f"{info.kind.value} {info.name} leaves methods abstract"
    assert registry.names(Kind.GENERATOR) == ["diffusers", "folder", "font", "synth"]


def test_unknown_name_lists_registered_and_closest_match():
    registry = ComponentRegistry()
    registry.add(GoodRecognizer)
    with pytest.raises(PluginError) as err:
        registry.get("recognizer", "godo", where="cfg.yaml:3: recognizer.name")
    msg = str(err.value)
    assert msg.startswith("cfg.yaml:3: recognizer.name: unknown recognizer 'godo'")
    assert "registered recognizers: good" in msg
    assert "did you mean 'good'?" in msg
    assert "sigframe_register_components" in msg  # says how to register one


def _cls(**attrs):
    base = {"kind": Kind.RECOGNIZER, "name": "x", "__doc__": "doc"}
    base.update(attrs)
    return type("X", (Component,), base)


class LooseParams(BaseModel):
    a: int = 1


@pytest.mark.parametrize(
    "cls, needle",
    [
        (_cls(kind="nonsense"), "kind='nonsense' is not one of"),
        (_cls(name=""), "name must be a non-empty string"),
        (_cls(Params=dict), "Params must be a pydantic BaseModel"),
        (_cls(Params=LooseParams), "must forbid extra keys"),
        (_cls(__doc__=None), "needs a docstring"),
        (int, "is not a subclass of sigframe.Component"),
    ],
)
def test_misdeclared_components_are_refused(cls, needle):
    with pytest.raises(PluginError, match=needle):
        ComponentRegistry().add(cls)


def test_same_name_twice_is_refused():
    registry = ComponentRegistry()
    registry.add(GoodRecognizer)
    other = _cls(name="good")
    with pytest.raises(PluginError, match="'good' is already registered"):
        registry.add(other)


def test_a_failing_plugin_is_reported_and_others_still_load():
    good = types.ModuleType("good_plugin")
    broken = types.ModuleType("broken_plugin")

    @hookimpl
    def sigframe_register_components(registry):
        registry.add(GoodRecognizer)

    good.sigframe_register_components = sigframe_register_components
    def register_broken(registry):
        raise RuntimeError("boom")

    broken.sigframe_register_components = hookimpl(register_broken)
    registry = build_registry(extra_plugins=[broken, good], entry_points=False)
    assert registry.names("recognizer") == ["good"]
    assert [(f.plugin, f.error) for f in registry.load_failures] == [
        ("broken_plugin", "RuntimeError: boom")
    ]


def test_params_are_validated_and_frozen():
    p = GoodRecognizer.Params(gamma_recall=0.5)
    with pytest.raises(Exception):
        GoodRecognizer.Params(gamma_recal=0.5)  # typo: extra keys are forbidden
    comp = GoodRecognizer(p)
    assert comp.params.gamma_recall == 0.5
    with pytest.raises(Exception):
        comp.params.gamma_recall = 1.0
