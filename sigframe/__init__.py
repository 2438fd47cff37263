"""sigframe: signage-aware exploration in open worlds using venue maps.

A plugin framework implementing Chen et al., "Signage-Aware Exploration in Open
World using Venue Maps", IEEE RA-L 2025. Public API for plugin authors:
:data:`hookimpl`, :class:`Component`, :class:`Params`, :class:`Kind`.
"""

from .hookspecs import hookimpl
from .registry import Component, ComponentRegistry, Kind, Params, build_registry, default_registry

__version__ = "0.1.0"

__all__ = [
    "Component",
    "ComponentRegistry",
    "Kind",
    "Params",
    "__version__",
    "build_registry",
    "default_registry",
    "hookimpl",
]
