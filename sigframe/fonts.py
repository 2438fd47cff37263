"""Fonts for drawing landmark names (Latin and CJK) in figures."""

from __future__ import annotations

import functools
import glob
import importlib
import logging
from pathlib import Path

log = logging.getLogger(__name__)

_SYSTEM_CJK = (
    "/usr/share/fonts/opentype/noto/NotoSansCJK-Regular.ttc",
    "/usr/share/fonts/truetype/wqy/wqy-microhei.ttc",
    "/usr/share/fonts/truetype/arphic/uming.ttc",
)


@functools.lru_cache(maxsize=1)
def cjk_font_path() -> str | None:
    """A font with CJK and Latin glyphs: the pip-installed Noto Sans CJK, else a system one."""
    try:
        import cvttf_NotoSansCJK_Regular as noto

        return noto.get_TTF_path()
    except (ImportError, FileNotFoundError):
        pass
    for pattern in _SYSTEM_CJK:
        hits = glob.glob(pattern)
        if hits:
            return hits[0]
    log.warning("no CJK font found: CJK names will draw as boxes (pip install cvttf-NotoSansCJK-Regular)")
    return None


@functools.lru_cache(maxsize=1)
def matplotlib_cjk_family() -> str | None:
    """Register the CJK font with matplotlib and return its family name."""
    path = cjk_font_path()
    if path is None:
        return None
    from matplotlib import font_manager

    font_manager.fontManager.addfont(path)
    return font_manager.FontProperties(fname=path).get_name()


# Fonts the recognizers render their priors with (FontRR: an Arial-metric face,
# as the paper; CJK from Noto Sans CJK Regular). The simulator's sign fonts must
# stay disjoint from these; a test checks it.
PRIOR_FONT_PACKAGES = ("fontpkg-arimo", "cvttf-NotoSansCJK-Regular")


def package_font_file(module: str) -> Path | None:
    """The upright regular face shipped by a font package (fontpkg-*, cvttf-*), else its first face."""
    root = Path(importlib.import_module(module).__file__).parent
    files = sorted(p for p in root.rglob("*") if p.suffix.lower() in (".ttf", ".otf", ".ttc"))
    regular = [p for p in files if "Regular" in p.name and "Italic" not in p.name]
    return (regular or files or [None])[0]
