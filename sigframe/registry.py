"""The typed component registry and the plugin manager that fills it.

Every swappable strategy of the pipeline is a *component*: a class with a
``kind`` (which stage it serves), a ``name`` (how configs select it), a pydantic
``Params`` model (its hyperparameters, defaults = the paper's Table I) and a
docstring that cites the part of the paper it implements. Plugins add component
classes through the :func:`~sigframe.hookspecs.sigframe_register_components`
hook; built-in plugins do it through the same ``sigframe`` entry-point group a
third-party package uses.
"""

from __future__ import annotations

import enum
import functools
import hashlib
import importlib.metadata
import inspect
import json
import logging
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import pluggy
from pydantic import BaseModel, ConfigDict
from rapidfuzz import process as fuzz_process

from . import hookspecs
from .errors import PluginError

if TYPE_CHECKING:
    from .types import RobotSpec

log = logging.getLogger(__name__)


class Kind(str, enum.Enum):
    """The pipeline stages a component can serve (one config section each)."""

    VENUE = "venue"  # reads a venue map (image, JSON, OSM indoor GeoJSON)
    ROUTE = "route"  # orders the landmarks into a route (paper IV-A)
    ENVIRONMENT = "environment"  # simulated mall, log replay, live robot
    SPOTTER = "spotter"  # text detection + latent features (paper IV-B, phi)
    GENERATOR = "generator"  # landmark name -> prior sign images
    RECOGNIZER = "recognizer"  # text instance -> landmark name (Eq. 1)
    FUSION = "fusion"  # 2D-to-3D text instance fusion (Eq. 2)
    ALIGNER = "aligner"  # venue map <-> world similarity transform
    PLANNER = "planner"  # next best pose (Eqs. 3-5)
    PATH_PLANNER = "path_planner"  # collision-free path to the next pose
    FRONTIER_DETECTOR = "frontier_detector"
    MAPPER = "mapper"


class Params(BaseModel):
    """Base of every component's ``Params`` model: unknown keys are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class Component:
    """Base class of all components.

    Subclasses set ``kind``, ``name`` and ``Params``; the registry checks them.
    ``__init__`` takes the validated params and the robot's
    :class:`~sigframe.types.RobotSpec` (None for components built before the
    environment, or outside an episode), so a component is built as
    ``Cls(Cls.Params(**raw), robot=spec)``, ``registry.build(kind, name, **raw)``
    or, from a config, ``spec.build(robot=...)``.

    ``fingerprint_version`` is bumped when a change of code changes what the
    component computes for the same params (it invalidates caches keyed by
    :meth:`fingerprint`).
    """

    kind: ClassVar[Kind]
    name: ClassVar[str]
    Params: ClassVar[type[Params]] = Params
    fingerprint_version: ClassVar[int] = 1

    def __init__(self, params: Params | None = None, *, robot: RobotSpec | None = None) -> None:
        self.params = params if params is not None else self.Params()
        self.robot = robot

    def fingerprint_inputs(self) -> list[Path]:
        """Files (or folders) whose content decides this component's output beyond its params.

        Path-valued params are included automatically; a component adds files
        it finds by itself (a model inside a package, a built int8 model)."""
        return []

    def fingerprint(self) -> str:
        """Identifies what this component computes: class, version, params and the content of its file inputs.

        Caches of derived data (prior features, quantised models) are keyed by it,
        so a new param, a new package version or an edited input file is a new key."""
        files = [*_path_params(self.params), *self.fingerprint_inputs()]
        doc = {
            "kind": Kind(self.kind).value,
            "name": self.name,
            "class": f"{type(self).__module__}.{type(self).__qualname__}",
            "version": _distribution_version(type(self).__module__),
            "fingerprint_version": self.fingerprint_version,
            "params": self.params.model_dump(mode="json", by_alias=True),
            "inputs": sorted(content_digest(Path(f)) for f in files),
        }
        return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:24]

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.params!r})"


def _path_params(model: BaseModel) -> list[Path]:
    out: list[Path] = []
    for value in dict(model).values():
        if isinstance(value, Path):
            out.append(value)
        elif isinstance(value, BaseModel):
            out.extend(_path_params(value))
    return out


@functools.lru_cache(maxsize=512)
def _digest_cached(root: str, stamp: tuple[tuple[str, int, int], ...]) -> str:
    """The digest of the files ``stamp`` lists (path, size, mtime), named relative to ``root``."""
    h = hashlib.sha256()
    base = Path(root)
    for name, _, _ in stamp:
        f = Path(name)
        h.update(str(f.relative_to(base) if base.is_dir() else f.name).encode())
        with open(f, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()[:24]


def content_digest(path: Path) -> str:
    """A digest of a file's bytes, or of every file (relative name + bytes) under a folder; "missing" if absent.

    Memoised per process on the files' sizes and modification times."""
    path = Path(path).resolve()
    if not path.exists():
        return f"missing:{path}"
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    stamp = tuple((str(f), f.stat().st_size, f.stat().st_mtime_ns) for f in files)
    return _digest_cached(str(path), stamp)


@functools.cache
def _distribution_version(module: str) -> str:
    top = module.split(".")[0]
    dists = importlib.metadata.packages_distributions().get(top, [])
    for dist in dists:
        try:
            return f"{dist}=={importlib.metadata.version(dist)}"
        except importlib.metadata.PackageNotFoundError:
            continue
    return "unversioned"


def kind_interface(kind: Kind) -> type[Component]:
    """The abstract base class (``sigframe.components``) a component of ``kind`` must subclass."""
    from . import components

    return components.INTERFACES[Kind(kind)]


@dataclass(frozen=True)
class ComponentInfo:
    """What the registry knows about one registered component class."""

    kind: Kind
    name: str
    cls: type[Component]
    plugin: str  # the plugin (entry point or registered module) that added it

    @property
    def summary(self) -> str:
        doc = inspect.getdoc(self.cls) or ""
        return doc.strip().splitlines()[0] if doc.strip() else ""

    def params_schema(self) -> list[dict[str, Any]]:
        """Each param's dotted name, type, default and description (nested models flattened)."""
        return schema_rows(self.cls.Params, "")

    def as_dict(self) -> dict[str, Any]:
        return {
            "kind": self.kind.value,
            "name": self.name,
            "class": f"{self.cls.__module__}.{self.cls.__qualname__}",
            "plugin": self.plugin,
            "summary": self.summary,
            "params": self.params_schema(),
        }


@dataclass(frozen=True)
class LoadFailure:
    """A plugin that could not be loaded; reported, never fatal to the others."""

    plugin: str
    error: str


@dataclass
class ComponentRegistry:
    """Component classes by kind and name, filled by ``sigframe_register_components``."""

    _components: dict[Kind, dict[str, ComponentInfo]] = field(default_factory=dict)
    load_failures: list[LoadFailure] = field(default_factory=list)
    plugins: list[tuple[str, object]] = field(default_factory=list)  # (label, module) of every loaded plugin
    _current_plugin: str = "<direct>"

    def add(self, cls: type[Component]) -> type[Component]:
        """Register ``cls``; returns it, so it can be used as a decorator too."""
        where = f"plugin {self._current_plugin!r}"
        if not (inspect.isclass(cls) and issubclass(cls, Component)):
            raise PluginError(f"{where}: {cls!r} is not a subclass of sigframe.Component")
        qual = cls.__qualname__
        kind = getattr(cls, "kind", None)
        try:
            kind = Kind(kind)
        except ValueError:
            kinds = ", ".join(k.value for k in Kind)
            raise PluginError(f"{where}: {qual}.kind={kind!r} is not one of: {kinds}") from None
        name = getattr(cls, "name", None)
        if not isinstance(name, str) or not name or name != name.strip():
            raise PluginError(f"{where}: {qual}.name must be a non-empty string, got {name!r}")
        params = getattr(cls, "Params", None)
        if not (inspect.isclass(params) and issubclass(params, BaseModel)):
            raise PluginError(f"{where}: {qual}.Params must be a pydantic BaseModel subclass")
        if params.model_config.get("extra") != "forbid":
            raise PluginError(f"{where}: {qual}.Params must forbid extra keys (subclass sigframe.Params)")
        if not (inspect.getdoc(cls) or "").strip() or cls.__doc__ is None:
            raise PluginError(f"{where}: {qual} needs a docstring citing what it implements")
        interface = kind_interface(kind)
        if not issubclass(cls, interface):
            raise PluginError(
                f"{where}: {qual} has kind={kind.value!r} but does not subclass "
                f"{interface.__module__}.{interface.__qualname__}, the interface of that kind"
            )
        missing = sorted(getattr(cls, "__abstractmethods__", ()))
        if missing:
            raise PluginError(
                f"{where}: {qual} does not implement {', '.join(missing)} of "
                f"{interface.__module__}.{interface.__qualname__}"
            )
        if not issubclass(params, interface.Params):
            raise PluginError(
                f"{where}: {qual}.Params must subclass {interface.__qualname__}.Params "
                f"(the params every {kind.value} has: {', '.join(interface.Params.model_fields)})"
            )
        by_name = self._components.setdefault(kind, {})
        if name in by_name and by_name[name].cls is not cls:
            prev = by_name[name]
            raise PluginError(
                f"{where}: {kind.value} {name!r} is already registered by plugin "
                f"{prev.plugin!r} ({prev.cls.__module__}.{prev.cls.__qualname__})"
            )
        by_name[name] = ComponentInfo(kind, name, cls, self._current_plugin)
        return cls

    def get(self, kind: Kind | str, name: str, where: str | None = None) -> ComponentInfo:
        """The component ``name`` of ``kind``; a clear error with the closest match if absent."""
        kind = Kind(kind)
        by_name = self._components.get(kind, {})
        if name in by_name:
            return by_name[name]
        at = f"{where}: " if where else ""
        known = sorted(by_name)
        msg = f"{at}unknown {kind.value} {name!r}"
        if known:
            msg += f"; registered {kind.value}s: {', '.join(known)}"
            best = fuzz_process.extractOne(name, known, score_cutoff=50)
            if best:
                msg += f"; did you mean {best[0]!r}?"
        else:
            msg += f"; no {kind.value} is registered"
        msg += (
            f". To add one, register a class with kind={kind.value!r} from a "
            f"@sigframe.hookimpl sigframe_register_components(registry) in a module named by an "
            f"entry point of group {hookspecs.ENTRY_POINT_GROUP!r}"
        )
        failed = [f.plugin for f in self.load_failures]
        if failed:
            msg += f" (plugins that failed to load: {', '.join(failed)})"
        raise PluginError(msg)

    def names(self, kind: Kind | str) -> list[str]:
        return sorted(self._components.get(Kind(kind), {}))

    def build(self, kind: Kind | str, name: str, *, robot: RobotSpec | None = None, **params: Any) -> Component:
        """An instance of the component ``name`` of ``kind`` with ``params`` validated by its ``Params``.

        A bad param raises ConfigError naming the component and field."""
        from pydantic import ValidationError

        from .errors import ConfigError

        info = self.get(kind, name)
        try:
            validated = info.cls.Params.model_validate(params)
        except ValidationError as err:
            # a check across fields (a model validator) has no field to name
            problems = "; ".join(
                f"{'.'.join(map(str, e['loc']))}: {e['msg']}" if e["loc"] else e["msg"] for e in err.errors()
            )
            raise ConfigError(f"{info.kind.value} {name!r}: {problems}") from None
        return info.cls(validated, robot=robot)

    def __iter__(self) -> Iterator[ComponentInfo]:
        for kind in Kind:
            for name in sorted(self._components.get(kind, {})):
                yield self._components[kind][name]

    def kinds(self) -> list[Kind]:
        return [k for k in Kind if self._components.get(k)]


def make_plugin_manager() -> pluggy.PluginManager:
    pm = pluggy.PluginManager(hookspecs.PROJECT_NAME)
    pm.add_hookspecs(hookspecs)
    return pm


def build_registry(extra_plugins: Iterable[object] = (), entry_points: bool = True) -> ComponentRegistry:
    """Load plugins and return a filled registry.

    Each entry point of the ``sigframe`` group is imported on its own: one that
    fails to import or to register is recorded in ``registry.load_failures`` (and
    logged) and the others still load.
    """
    pm = make_plugin_manager()
    registry = ComponentRegistry()
    plugins: list[tuple[str, object]] = []
    if entry_points:
        seen: set[str] = set()
        for ep in sorted(
            importlib.metadata.entry_points(group=hookspecs.ENTRY_POINT_GROUP),
            key=lambda e: e.name,
        ):
            label = _entry_point_label(ep)
            if label in seen:  # the same distribution visible twice on sys.path
                continue
            seen.add(label)
            try:
                plugins.append((label, ep.load()))
            except Exception as err:  # any import error is the plugin's
                registry.load_failures.append(LoadFailure(label, f"{type(err).__name__}: {err}"))
    for i, mod in enumerate(extra_plugins):
        plugins.append((getattr(mod, "__name__", f"plugin-{i}"), mod))
    for label, mod in plugins:
        try:
            pm.register(mod, name=label)
        except ValueError as err:  # e.g. the same module registered twice
            registry.load_failures.append(LoadFailure(label, str(err)))
            continue
        registry.plugins.append((label, mod))
        impls = [impl for impl in pm.hook.sigframe_register_components.get_hookimpls() if impl.plugin is mod]
        for impl in impls:
            registry._current_plugin = label
            try:
                impl.function(registry=registry)
            except Exception as err:  # a failing plugin is reported, the others still load
                registry.load_failures.append(LoadFailure(label, f"{type(err).__name__}: {err}"))
    registry._current_plugin = "<direct>"
    for failure in registry.load_failures:
        log.warning("plugin %s failed to load: %s", failure.plugin, failure.error)
    return registry


_default_registry: ComponentRegistry | None = None


def default_registry() -> ComponentRegistry:
    """The registry of all installed plugins, loaded once per process."""
    global _default_registry
    if _default_registry is None:
        _default_registry = build_registry()
    return _default_registry


def _entry_point_label(ep: importlib.metadata.EntryPoint) -> str:
    dist = getattr(ep, "dist", None)
    return f"{dist.name}:{ep.name}" if dist is not None else ep.name


def schema_rows(model: type[BaseModel], prefix: str = "") -> list[dict[str, Any]]:
    """Each field's dotted name, type, default, bounds and description (nested models flattened)."""
    rows = []
    for pname, f in model.model_fields.items():
        ann = f.annotation
        if inspect.isclass(ann) and issubclass(ann, BaseModel):
            rows.extend(schema_rows(ann, f"{prefix}{pname}."))
            continue
        default = None if f.is_required() else f.get_default(call_default_factory=True)
        rows.append(
            {
                "name": prefix + pname,
                "type": _type_name(ann),
                "default": _jsonable(default),
                "required": f.is_required(),
                "bounds": field_bounds(f),
                "description": f.description or "",
            }
        )
    return rows


_BOUND_SYMBOLS = (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<"))


def field_bounds(f: Any) -> str:
    """A field's numeric bounds as text, e.g. ``> 0, <= 2.0`` ('' when it has none)."""
    parts = []
    for meta in f.metadata:
        for attr, symbol in _BOUND_SYMBOLS:
            value = getattr(meta, attr, None)
            if value is not None:
                parts.append(f"{symbol} {value:g}" if isinstance(value, (int, float)) else f"{symbol} {value}")
    return ", ".join(parts)


def _type_name(annotation: Any) -> str:
    if inspect.isclass(annotation) and not getattr(annotation, "__args__", None):
        return annotation.__name__
    return str(annotation).replace("typing.", "")


def _jsonable(value: Any) -> Any:
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    return str(value)
