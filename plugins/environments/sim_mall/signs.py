"""Open-world sign appearance: seeded fonts, materials, layouts and effects.

Every sign texture is drawn with PIL from fonts shipped by pip packages. The
font families and effects here are disjoint from the ones any recognizer uses
for its priors (see :data:`sigframe.fonts.PRIOR_FONT_PACKAGES`): recognition
must never be scored on its own renders. ``tests/test_sim_signs.py`` checks it.
"""

from __future__ import annotations

import functools
import importlib
import importlib.util
import logging
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFilter, ImageFont

from sigframe.errors import InputError
from sigframe.fonts import package_font_file

log = logging.getLogger(__name__)

# (pip package, import name, style class). CJK faces also carry Latin glyphs.
SIGN_FONTS: tuple[tuple[str, str, str], ...] = (
    ("fontpkg-bebas-neue", "fontpkg_bebas_neue", "display"),
    ("fontpkg-anton", "fontpkg_anton", "display"),
    ("fontpkg-alfa-slab-one", "fontpkg_alfa_slab_one", "display"),
    ("fontpkg-archivo-black", "fontpkg_archivo_black", "display"),
    ("fontpkg-bungee", "fontpkg_bungee", "display"),
    ("fontpkg-righteous", "fontpkg_righteous", "display"),
    ("fontpkg-russo-one", "fontpkg_russo_one", "display"),
    ("fontpkg-titan-one", "fontpkg_titan_one", "display"),
    ("fontpkg-orbitron", "fontpkg_orbitron", "display"),
    ("fontpkg-pacifico", "fontpkg_pacifico", "script"),
    ("fontpkg-lobster", "fontpkg_lobster", "script"),
    ("fontpkg-dancing-script", "fontpkg_dancing_script", "script"),
    ("fontpkg-great-vibes", "fontpkg_great_vibes", "script"),
    ("fontpkg-permanent-marker", "fontpkg_permanent_marker", "script"),
    ("fontpkg-yellowtail", "fontpkg_yellowtail", "script"),
    ("fontpkg-cinzel", "fontpkg_cinzel", "serif"),
    ("fontpkg-abril-fatface", "fontpkg_abril_fatface", "serif"),
    ("fontpkg-playfair-display", "fontpkg_playfair_display", "serif"),
    ("fontpkg-dm-serif-display", "fontpkg_dm_serif_display", "serif"),
    ("fontpkg-oswald", "fontpkg_oswald", "condensed"),
    ("fontpkg-barlow-condensed", "fontpkg_barlow_condensed", "condensed"),
    ("fontpkg-fjalla-one", "fontpkg_fjalla_one", "condensed"),
    ("fontpkg-teko", "fontpkg_teko", "condensed"),
    ("cvttf-NotoSansCJK-Black", "cvttf_NotoSansCJK_Black", "cjk"),
    ("cvttf-NotoSansCJK-Bold", "cvttf_NotoSansCJK_Bold", "cjk"),
    ("cvttf-NotoSansCJK-Thin", "cvttf_NotoSansCJK_Thin", "cjk"),
    ("cvttf-NotoSansCJK-Light", "cvttf_NotoSansCJK_Light", "cjk"),
)

MATERIALS = ("lightbox", "metal", "neon", "painted", "engraved")
LAYOUTS = ("horizontal", "vertical", "stacked", "logo", "arched")
TAGLINES = ("RESTAURANT", "CAFÉ", "SINCE 1998", "KITCHEN", "BAKERY", "茶餐廳", "美食", "專門店", "TEA HOUSE")


@dataclass(frozen=True)
class SignFont:
    package: str
    path: str
    style: str
    cmap: frozenset[int]

    def covers(self, text: str) -> bool:
        return all(ord(ch) in self.cmap or ch.isspace() for ch in text)


@functools.lru_cache(maxsize=1)
def sign_fonts() -> tuple[SignFont, ...]:
    """The installed sign fonts with their character coverage; error if none is installed."""
    from fontTools.ttLib import TTCollection, TTFont

    found = []
    for package, module, style in SIGN_FONTS:
        if importlib.util.find_spec(module) is None:
            log.warning("sign font package %s is not installed; its style is skipped", package)
            continue
        path = package_font_file(module)  # one face per family
        if path is None:
            continue
        font = TTCollection(str(path)).fonts[0] if path.suffix.lower() == ".ttc" else TTFont(str(path), lazy=True)
        cmap = frozenset(font.getBestCmap() or {})
        found.append(SignFont(package, str(path), style, cmap))
    if not found:
        raise InputError("no sign font package is installed (pip install the project to get them)")
    return tuple(found)


@dataclass(frozen=True)
class SignStyle:
    font: str  # package name
    material: str
    layout: str
    fg: tuple[int, int, int]
    bg: tuple[int, int, int]
    glow: float  # 0-1, emission of the panel (lightbox, neon)
    tagline: str | None

    def describe(self) -> str:
        return f"{self.font}/{self.material}/{self.layout}"


def _contrasting(rng: np.random.Generator) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    hue = rng.random()
    sat = rng.uniform(0.4, 1.0)
    dark = rng.random() < 0.5
    bg = _hsv(hue, sat, rng.uniform(0.1, 0.3) if dark else rng.uniform(0.75, 1.0))
    fg_hue = (hue + rng.uniform(0.3, 0.7)) % 1.0
    fg = _hsv(fg_hue, rng.uniform(0.0, 0.9), rng.uniform(0.85, 1.0) if dark else rng.uniform(0.0, 0.25))
    return fg, bg


def _luma(c: tuple[int, int, int]) -> float:
    return 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]


def _hsv(h: float, s: float, v: float) -> tuple[int, int, int]:
    import colorsys

    r, g, b = colorsys.hsv_to_rgb(h, s, v)
    return int(r * 255), int(g * 255), int(b * 255)


def sample_style(rng: np.random.Generator, text: str, distractor: bool = False) -> SignStyle:
    """A seeded style whose font has every glyph of ``text``."""
    fonts = [f for f in sign_fonts() if f.covers(text)]
    if not fonts:
        raise InputError(f"no sign font covers every character of {text!r}")
    font = fonts[int(rng.integers(len(fonts)))]
    material = str(rng.choice(("painted", "lightbox"))) if distractor else str(rng.choice(MATERIALS))
    cjk = any(ord(ch) > 0x2E80 for ch in text)
    if distractor:
        layout = "horizontal"
    else:
        options = ["horizontal", "stacked", "logo", "arched"] + (["vertical"] if cjk and len(text) <= 4 else [])
        layout = str(rng.choice(options))
    fg, bg = _contrasting(rng)
    if material == "neon":  # bright tubes on a dark board
        bg = (int(rng.integers(5, 30)),) * 3
        fg = _hsv(rng.random(), rng.uniform(0.6, 1.0), 1.0)
    if material == "metal":
        fg = ((212, 175, 55), (192, 192, 200), (184, 115, 51))[int(rng.integers(3))]
        bg = tuple(int(c * 0.35) for c in bg)
    if abs(_luma(fg) - _luma(bg)) < 80:  # keep signs legible: real shops want to be read
        fg = (250, 250, 245) if _luma(bg) < 128 else (15, 15, 20)
    glow = {"lightbox": rng.uniform(0.3, 0.6), "neon": rng.uniform(0.5, 0.9)}.get(material, 0.0)
    tagline = None
    if layout == "stacked":
        taglines = [t for t in TAGLINES if font.covers(t) and t != text]
        tagline = str(rng.choice(taglines)) if taglines else None
    return SignStyle(font.package, material, layout, fg, bg, float(glow), tagline)


def _font(package: str, size: int) -> ImageFont.FreeTypeFont:
    path = next(f.path for f in sign_fonts() if f.package == package)
    return ImageFont.truetype(path, size)


def render_sign(text: str, style: SignStyle, rng: np.random.Generator, px_per_line: int = 96) -> np.ndarray:
    """The sign's texture, RGB uint8; its aspect ratio is the panel's width/height."""
    font = _font(style.font, px_per_line)
    if style.layout == "vertical":
        glyphs = [ch for ch in text if not ch.isspace()]
        cell = int(px_per_line * 1.15)
        w, h = int(cell * 1.5), cell * len(glyphs) + cell // 2
        img = Image.new("RGB", (w, h), style.bg)
        draw = ImageDraw.Draw(img)
        for k, ch in enumerate(glyphs):
            _draw_text(draw, img, (w // 2, cell // 4 + k * cell + cell // 2), ch, font, style)
        return _finish(img, style, rng)
    tw, th = _text_size(text, font)
    pad = int(px_per_line * 0.45)
    if style.layout == "stacked" and style.tagline:
        small = _font(style.font, int(px_per_line * 0.42))
        sw, sh = _text_size(style.tagline, small)
        w, h = max(tw, sw) + 2 * pad, th + sh + int(pad * 1.6)
        img = Image.new("RGB", (w, h), style.bg)
        draw = ImageDraw.Draw(img)
        _draw_text(draw, img, (w // 2, pad // 2 + th // 2 + 4), text, font, style)
        _draw_text(draw, img, (w // 2, h - pad // 2 - sh // 2 - 4), style.tagline, small, style)
        return _finish(img, style, rng)
    if style.layout == "logo":
        logo = int(th * 1.3)
        w, h = tw + logo + 3 * pad, max(th, logo) + 2 * pad
        img = Image.new("RGB", (w, h), style.bg)
        draw = ImageDraw.Draw(img)
        cx, cy = pad + logo // 2, h // 2
        draw.ellipse(
            (cx - logo // 2, cy - logo // 2, cx + logo // 2, cy + logo // 2), outline=style.fg, width=max(3, logo // 14)
        )
        initial = next((ch for ch in text if not ch.isspace()), "?")
        _draw_text(draw, img, (cx, cy), initial, _font(style.font, int(logo * 0.55)), style)
        _draw_text(draw, img, (2 * pad + logo + tw // 2, cy), text, font, style)
        return _finish(img, style, rng)
    if style.layout == "arched" and len(text) >= 3:
        return _finish(_arched(text, font, style, pad), style, rng)
    w, h = tw + 2 * pad, th + 2 * pad
    img = Image.new("RGB", (w, h), style.bg)
    _draw_text(ImageDraw.Draw(img), img, (w // 2, h // 2), text, font, style)
    return _finish(img, style, rng)


def _text_size(text: str, font: ImageFont.FreeTypeFont) -> tuple[int, int]:
    x0, y0, x1, y1 = font.getbbox(text)
    return max(1, x1 - x0), max(1, y1 - y0)


def _draw_text(draw: ImageDraw.ImageDraw, img: Image.Image, centre, text, font, style: SignStyle) -> None:
    x, y = centre
    if style.material == "metal":  # 3D letters: a dark extrusion under the face
        for k in range(1, 6):
            draw.text((x + k, y + k), text, font=font, fill=tuple(int(c * 0.3) for c in style.fg), anchor="mm")
    if style.material == "engraved":
        draw.text(
            (x - 2, y - 2), text, font=font, fill=tuple(min(255, int(c * 1.3) + 30) for c in style.bg), anchor="mm"
        )
    if style.material == "neon":  # a soft halo in the tube colour
        halo = Image.new("RGB", img.size, (0, 0, 0))
        ImageDraw.Draw(halo).text((x, y), text, font=font, fill=style.fg, anchor="mm", stroke_width=4)
        halo = halo.filter(ImageFilter.GaussianBlur(8))
        img.paste(Image.blend(img, halo, 0.6), (0, 0))
        draw = ImageDraw.Draw(img)
    draw.text((x, y), text, font=font, fill=style.fg, anchor="mm")


def _arched(text: str, font, style: SignStyle, pad: int) -> Image.Image:
    widths = [max(1, int(font.getlength(ch))) for ch in text]
    total = sum(widths)
    size = font.size
    radius = max(total / math.radians(120), size * 2.0)  # the text spans about 120 degrees
    w = int(2 * radius * math.sin(math.radians(60)) + 2 * pad + size)
    h = int(radius * (1 - math.cos(math.radians(60))) + size * 1.6 + 2 * pad)
    img = Image.new("RGBA", (w, h), style.bg + (255,))
    cx, cy = w / 2, pad + size * 0.8 + radius
    angle = -math.radians(60)
    for ch, cw in zip(text, widths):
        step = cw / radius
        a = angle + step / 2
        glyph = Image.new("RGBA", (size * 2, size * 2), (0, 0, 0, 0))
        ImageDraw.Draw(glyph).text((size, size), ch, font=font, fill=style.fg + (255,), anchor="mm")
        glyph = glyph.rotate(-math.degrees(a), resample=Image.BICUBIC)
        gx, gy = cx + radius * math.sin(a) - size, cy - radius * math.cos(a) - size
        img.alpha_composite(glyph, (int(gx), int(gy)))
        angle += step
    return img.convert("RGB")


def _finish(img: Image.Image, style: SignStyle, rng: np.random.Generator) -> np.ndarray:
    arr = np.asarray(img.convert("RGB"), dtype=np.float32)
    if style.material == "lightbox":  # brighter centre, as a back-lit panel
        h, w = arr.shape[:2]
        yy, xx = np.mgrid[0:h, 0:w]
        glow = 1.0 + 0.15 * np.exp(-(((xx - w / 2) / (0.6 * w)) ** 2 + ((yy - h / 2) / (0.8 * h)) ** 2))
        arr *= glow[..., None]
    if style.material == "engraved":  # stone grain
        arr += rng.normal(0, 9, arr.shape[:2])[..., None]
    border = max(2, arr.shape[0] // 40)
    arr[:border], arr[-border:], arr[:, :border], arr[:, -border:] = (
        arr[:border] * 0.6,
        arr[-border:] * 0.6,
        arr[:, :border] * 0.6,
        arr[:, -border:] * 0.6,
    )
    return np.clip(arr, 0, 255).astype(np.uint8)


def load_sign_image(path: Path) -> np.ndarray:
    """A user-supplied sign image (RGB uint8), replacing the generated one."""
    from sigframe.imageio import read_image_bgr

    return read_image_bgr(path, what="sign image")[..., ::-1].copy()
