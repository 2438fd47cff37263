"""The on-disk cache of derived data (``$SIGFRAME_CACHE``, else ``~/.cache/sigframe``).

Prior features and quantised models are derived from inputs the user has, so
a cache entry must never be the reason a run fails. :func:`cached_file` reads
an entry only after its ``validate`` accepts it; an entry that fails (a
truncated or garbage file, a wrong shape, another key) is logged with its path,
removed and built again. Entries are written to a unique temporary file in the
same folder, validated, then renamed into place: a reader never sees half a
file, and when several processes (Ray workers on one host) build the same entry
at once, each renames a whole, valid file and the last one wins.
"""

from __future__ import annotations

import logging
import os
import uuid
from collections.abc import Callable
from pathlib import Path

log = logging.getLogger(__name__)


def cache_dir() -> Path:
    """Where derived data is cached: $SIGFRAME_CACHE, else ~/.cache/sigframe."""
    return Path(os.environ.get("SIGFRAME_CACHE", Path.home() / ".cache" / "sigframe"))


def temporary_sibling(path: Path) -> Path:
    """A unique temporary name beside ``path`` with the same suffix (so format-by-suffix writers keep it)."""
    return path.with_name(f".{path.stem}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp{path.suffix}")


def cached_file(path: Path, build: Callable[[Path], None], validate: Callable[[Path], None], what: str) -> Path:
    """``path`` once it holds a valid entry: the cached one if ``validate`` accepts it, else a fresh build.

    ``build(tmp)`` writes the entry to ``tmp``; ``validate(p)`` raises on a bad
    entry. A build that fails or writes an invalid entry raises; nothing is
    left behind."""
    path = Path(path)
    if path.exists():
        try:
            validate(path)
            return path
        except Exception as err:  # any failure to read derived data means: rebuild it
            log.warning(
                "%s cache entry %s is unusable (%s: %s); removing and rebuilding it",
                what,
                path,
                type(err).__name__,
                err,
            )
            path.unlink(missing_ok=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temporary_sibling(path)
    try:
        build(tmp)
        validate(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
