"""The compared methods of the paper as named presets (``sigframe methods``; ``bench explore --method NAME``).

A method is a label plus the ``--set`` overrides that turn a venue config into
it, so compared methods differ only in plugin names and params. Presets are
YAML files (``description``, ``paper``, ``set``, and optionally ``extends``:
the preset whose overrides come first, so an ablation names only what it
changes) in this package's ``methods/`` folder; a ``--method`` may also name a
preset file of one's own (``--method my-method.yaml``, whose ``extends`` may be
a shipped preset or a file beside it) or be written inline
(``'LABEL: KEY=VALUE ...'``).
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..errors import ConfigError

PRESETS = Path(__file__).parent / "methods"


@dataclass(frozen=True)
class Method:
    label: str
    overrides: tuple[str, ...] = ()
    description: str = ""
    paper: str = ""

    @classmethod
    def parse(cls, text: str) -> Method:
        """A preset name, a preset file, or ``LABEL: KEY=VALUE [KEY=VALUE ...]`` (overrides separated by spaces)."""
        if ":" not in text:
            path = Path(text)
            if path.suffix in (".yaml", ".yml"):
                return read_method(path)
            if (PRESETS / f"{text}.yaml").exists():
                return read_method(PRESETS / f"{text}.yaml")
            # a misspelt preset would otherwise run the configs as they are under its name
            shipped = shipped_names()
            close = [n for n in shipped if n.startswith(text)][:3] or difflib.get_close_matches(text, shipped, n=3)
            hint = f"did you mean {' or '.join(close)}? " if close else ""
            raise ConfigError(
                f"--method {text!r}: no such preset ({hint}`sigframe methods` lists them), no preset file "
                f"(*.yaml) and no 'LABEL: KEY=VALUE ...' (write '{text}:' for the configs as they are)"
            )
        label, _, rest = text.partition(":")
        label = label.strip()
        if not label or "/" in label:
            raise ConfigError(
                f"--method {text!r}: needs a label without '/' before ':' (e.g. 'baseline: planner.name=rrt-exploration')"
            )
        overrides = tuple(rest.split())
        bad = [o for o in overrides if "=" not in o]
        if bad:
            raise ConfigError(f"--method {text!r}: overrides must be KEY=VALUE, got {', '.join(bad)}")
        return cls(label, overrides)


def read_method(path: Path, _seen: tuple[Path, ...] = ()) -> Method:
    """A method preset file; its label is the file's stem."""
    path = Path(path)
    if path.resolve() in _seen:
        chain = " -> ".join(p.stem for p in (*_seen, path.resolve()))
        raise ConfigError(f"{path}: extends itself in a loop ({chain})")
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"--method {path}: no such method file") from None
    except yaml.YAMLError as err:
        raise ConfigError(f"{path}: malformed YAML: {err}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("set", []), list):
        raise ConfigError(f"{path}: a method is a mapping with 'description', 'paper' and a list 'set' of KEY=VALUE")
    unknown = set(doc) - {"description", "paper", "set", "extends"}
    if unknown:
        raise ConfigError(
            f"{path}: unknown keys {', '.join(sorted(unknown))}; allowed: description, paper, set, extends"
        )
    overrides = tuple(str(o) for o in doc.get("set") or [])
    bad = [o for o in overrides if "=" not in o]
    if bad:
        raise ConfigError(f"{path}: set: entries must be KEY=VALUE, got {', '.join(bad)}")
    if doc.get("extends") is not None:
        overrides = _base_of(path, str(doc["extends"]), (*_seen, path.resolve())).overrides + overrides
    return Method(path.stem, overrides, str(doc.get("description", "")), str(doc.get("paper", "")))


def _base_of(path: Path, base: str, seen: tuple[Path, ...]) -> Method:
    """The preset ``base`` that ``path`` extends: a file beside it, else a shipped preset."""
    for candidate in (path.parent / base, path.parent / f"{base}.yaml", PRESETS / f"{base}.yaml"):
        if candidate.is_file():
            return read_method(candidate, seen)
    shipped = ", ".join(shipped_names())
    raise ConfigError(f"{path}: extends {base!r}: no such preset beside it or shipped (shipped: {shipped})")


def shipped_names() -> list[str]:
    """The shipped presets' names, sorted."""
    return [p.stem for p in sorted(PRESETS.glob("*.yaml"))]


def presets() -> list[Method]:
    """Every shipped preset, by name."""
    return [read_method(PRESETS / f"{n}.yaml") for n in shipped_names()]
