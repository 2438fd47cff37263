"""User-facing errors.

Every error a user can cause (a bad file, a bad config, an unknown plugin) is a
:class:`SigframeError`. The CLI prints its message on one line and exits non-zero
without a traceback; anything else is a bug and keeps its traceback.
"""

from __future__ import annotations


class SigframeError(Exception):
    """Base class of errors caused by user input. ``str(err)`` is the full message."""

    exit_code = 2


class ConfigError(SigframeError):
    """A config file or ``--set`` override is malformed or does not validate."""


class PluginError(SigframeError):
    """A plugin is unknown, misdeclared, or failed to load."""


class InputError(SigframeError):
    """An input file (image, venue map, GeoJSON, ...) is missing, unreadable or unusable."""


class VenueMapError(InputError):
    """A venue map could not be read or holds no usable landmarks."""
