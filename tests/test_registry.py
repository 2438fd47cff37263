from __future__ import annotations

import types

import pytest
from pydantic import BaseModel, Field, ValidationError

from sigframe import Component, Kind, Params, build_registry, hookimpl
from sigframe.components import Recognizer
from sigframe.errors import ConfigError, PluginError
from sigframe.registry import ComponentRegistry
from sigframe.signage import Match


class GoodRecognizer(Recognizer):
    """A test recognizer (no paper section)."""

    name = "good"

    class Params(Recognizer.Params):
        boost: float = Field(0.0, ge=0, le=1, description="added to every score")

    def prepare(self, names, spotter, generator):
        self.names = list(names)

    def rank(self, evidence, candidates=None):
        return [Match(n, 0.5 + self.params.boost) for n in self.names if candidates is None or n in candidates]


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
    return type("X", (GoodRecognizer,), base)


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
        (
            _cls(Params=type("P", (Params,), {"__annotations__": {"a": int}, "a": 1})),
            r"Params must subclass Recognizer.Params \(the params every recognizer has: h, gamma_recall\)",
        ),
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
    assert [(f.plugin, f.error) for f in registry.load_failures] == [("broken_plugin", "RuntimeError: boom")]


def test_params_are_validated_and_frozen():
    p = GoodRecognizer.Params(gamma_recall=0.5)
    with pytest.raises(ValidationError, match="gamma_recal"):
        GoodRecognizer.Params(gamma_recal=0.5)  # typo: extra keys are forbidden
    comp = GoodRecognizer(p)
    assert comp.params.gamma_recall == 0.5
    with pytest.raises(ValidationError, match="frozen"):
        comp.params.gamma_recall = 1.0


def test_a_class_that_does_not_implement_its_kinds_interface_is_refused():
    class NotARecognizer(Component):
        """Says it is a recognizer but is a bare Component."""

        kind = Kind.RECOGNIZER
        name = "bare"

    with pytest.raises(PluginError, match="does not subclass sigframe.components.Recognizer"):
        ComponentRegistry().add(NotARecognizer)

    class HalfRecognizer(Recognizer):
        """Prepares priors but cannot rank."""

        name = "half"

        def prepare(self, names, spotter, generator):
            pass

    with pytest.raises(PluginError, match=r"HalfRecognizer does not implement rank of sigframe.components.Recognizer"):
        ComponentRegistry().add(HalfRecognizer)


def test_registry_build_validates_params_and_hands_over_the_robot():
    registry = ComponentRegistry()
    registry.add(GoodRecognizer)
    rec = registry.build("recognizer", "good", boost=0.25, robot=None)
    rec.prepare(["a", "b"], None, None)
    assert rec.rank(None, {"b"}) == [Match("b", 0.75)]
    with pytest.raises(ConfigError, match="recognizer 'good': boost: Input should be less than or equal to 1"):
        registry.build("recognizer", "good", boost=3)
    with pytest.raises(PluginError, match="unknown recognizer 'god'"):
        registry.build("recognizer", "god")


def test_fingerprint_follows_params_and_the_content_of_file_inputs(tmp_path):
    from sigframe.registry import content_digest

    registry = build_registry()
    folder = tmp_path / "priors"
    folder.mkdir()
    (folder / "Alpha.png").write_bytes(b"one")
    gen = registry.build("generator", "folder", path=folder)
    same = registry.build("generator", "folder", path=folder)
    assert gen.fingerprint() == same.fingerprint()
    assert registry.build("generator", "folder", path=folder, on_missing="skip").fingerprint() != gen.fingerprint()
    before = gen.fingerprint()
    (folder / "Alpha.png").write_bytes(b"edited prior image")  # same path, new content: a new key
    assert gen.fingerprint() != before
    assert content_digest(tmp_path / "absent").startswith("missing:")
    font = registry.build("generator", "font")
    assert font.fingerprint() != registry.build("generator", "font", size_px=32).fingerprint()
