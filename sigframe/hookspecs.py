"""pluggy hook specifications of sigframe.

A plugin is any module named by an entry point in the ``sigframe`` group (or
registered on the plugin manager directly) that implements these hooks::

    from sigframe import hookimpl

    @hookimpl
    def sigframe_register_components(registry):
        registry.add(MyRecognizer)

This is the pattern of tox's ``tox_register_tox_env(register)``: hooks hand
classes to a typed registry instead of returning loose objects.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pluggy

if TYPE_CHECKING:
    from .registry import ComponentRegistry

PROJECT_NAME = "sigframe"
ENTRY_POINT_GROUP = "sigframe"

hookspec = pluggy.HookspecMarker(PROJECT_NAME)
hookimpl = pluggy.HookimplMarker(PROJECT_NAME)


@hookspec
def sigframe_register_components(registry: ComponentRegistry) -> None:
    """Add component classes to ``registry`` with ``registry.add(cls)``."""
