"""Prior generators: landmark name -> prior sign images o' (paper IV-B, offline stage)."""

from __future__ import annotations

import csv
import functools
import hashlib
import logging
from pathlib import Path
from typing import ClassVar

import numpy as np
from PIL import Image, ImageDraw, ImageFilter, ImageFont
from pydantic import Field

from sigframe import hookimpl
from sigframe.components import Generator
from sigframe.errors import InputError
from sigframe.fonts import cjk_font_path, package_font_file
from sigframe.imageio import read_image_bgr
from sigframe.registry import Params

log = logging.getLogger(__name__)


def _font_file(module: str) -> str:
    path = package_font_file(module)
    if path is None:
        raise InputError(f"font package {module} has no font file")
    return str(path)


def _needs_cjk(text: str) -> bool:
    return any(ord(ch) > 0x2E80 for ch in text)


def _prior_font_files() -> list[Path]:
    """The font files the plain priors are drawn with (their content keys the prior cache)."""
    cjk = cjk_font_path()
    return [Path(_font_file("fontpkg_arimo")), *([Path(cjk)] if cjk else [])]


def _plain_render(text: str, size: int, fg=(0, 0, 0), bg=(255, 255, 255), pad: float = 0.35) -> Image.Image:
    """The name in the prior font (Arimo; Noto Sans CJK Regular for CJK), on a plain ground."""
    path = cjk_font_path() if _needs_cjk(text) else _font_file("fontpkg_arimo")
    if path is None:
        raise InputError("no CJK font for prior rendering (pip install cvttf-NotoSansCJK-Regular)")
    font = ImageFont.truetype(path, size)
    x0, y0, x1, y1 = font.getbbox(text)
    p = int(size * pad)
    img = Image.new("RGB", (x1 - x0 + 2 * p, y1 - y0 + 2 * p), bg)
    ImageDraw.Draw(img).text((p - x0, p - y0), text, font=font, fill=fg)
    return img


class FontGenerator(Generator):
    """FontRR priors: the name rendered in one plain font (paper V-B; the paper used Arial).

    Arimo (metric-compatible with Arial) for Latin, Noto Sans CJK Regular for
    CJK; black on white, plus white on black (signs are often light on dark).
    """

    name: ClassVar[str] = "font"

    class Params(Params):
        size_px: int = Field(64, ge=16, le=256, description="font size of the rendering")
        inverted: bool = Field(True, description="also render light text on a dark ground")

    def fingerprint_inputs(self) -> list[Path]:
        return _prior_font_files()

    def generate(self, name: str) -> list[np.ndarray]:
        imgs = [np.asarray(_plain_render(name, self.params.size_px))]
        if self.params.inverted:
            imgs.append(np.asarray(_plain_render(name, self.params.size_px, fg=(255, 255, 255), bg=(0, 0, 0))))
        return imgs


class FolderGenerator(Generator):
    """Pre-generated prior images from a folder (DiffusionRR with the paper's AnyText priors).

    ``names.csv`` (columns ``file,name``, optionally ``scene``) maps files to
    landmark names; without it, a file's stem is its name.
    """

    name: ClassVar[str] = "folder"

    class Params(Params):
        path: Path = Field(description="folder of prior images (searched recursively)")
        names_csv: Path | None = Field(None, description="file,name[,scene] table; default: PATH/names.csv")
        on_missing: str = Field("error", pattern="^(error|skip)$", description="a name with no image: error or skip")

    @functools.cached_property
    def _table_cached(self) -> dict[str, list[Path]]:
        return self._table()

    def _table(self) -> dict[str, list[Path]]:
        root = Path(self.params.path)
        if not root.is_dir():
            raise InputError(f"generator.params.path: {root} is not a folder")
        table_path = self.params.names_csv or root / "names.csv"
        table: dict[str, list[Path]] = {}
        files = {p.name: p for p in root.rglob("*") if p.suffix.lower() in (".png", ".jpg", ".jpeg", ".webp")}
        if Path(table_path).exists():
            with open(table_path, encoding="utf-8") as fh:
                rows = list(csv.DictReader(fh))
            if rows and not {"file", "name"} <= set(rows[0]):
                raise InputError(f"{table_path}: needs columns file,name")
            for row in rows:
                path = files.get(Path(row["file"]).name)
                if path is None:  # a table may cover several venues' folders
                    log.debug("%s: %s (for %r) is not in %s", table_path, row["file"], row["name"], root)
                    continue
                table.setdefault(" ".join(row["name"].split()), []).append(path)
        else:
            for path in files.values():
                table.setdefault(path.stem, []).append(path)
        return table

    def generate(self, name: str) -> list[np.ndarray]:
        table = self._table_cached
        paths = table.get(" ".join(name.split()))
        if not paths:
            msg = f"no prior image for {name!r} in {self.params.path} (it has: {', '.join(sorted(table)) or 'none'})"
            if self.params.on_missing == "skip":
                log.warning(msg)
                return []
            raise InputError(msg)
        return [read_image_bgr(p, what="prior image")[..., ::-1].copy() for p in paths]


class SynthGenerator(Generator):
    """Weights-free stylised priors: our stand-in for DiffusionRR where no diffusion model is at hand.

    Several variants per name: plain-font text with outlines, colour grounds,
    gradients, italic shear, perspective and blur; fonts and effects disjoint
    from the simulator's sign styles (it uses neither lightbox glow, metal
    extrusion, neon halo, engraving, nor its font families).
    """

    name: ClassVar[str] = "synth"

    class Params(Params):
        variants: int = Field(6, ge=1, le=32, description="prior images per name")
        size_px: int = Field(64, ge=16, le=256)
        seed: int = Field(0, ge=0, le=2**32 - 1)

    def fingerprint_inputs(self) -> list[Path]:
        return _prior_font_files()

    def generate(self, name: str) -> list[np.ndarray]:
        seed = int(hashlib.sha1(f"{self.params.seed}:{name}".encode()).hexdigest()[:8], 16)
        rng = np.random.default_rng(seed)
        out = []
        for k in range(self.params.variants):
            dark = k % 2 == 1
            hue = rng.random()
            bg = tuple(int(c) for c in (np.array(_hsv(hue, rng.uniform(0.2, 0.9), 0.2 if dark else 0.92)) * 255))
            fg = (245, 245, 240) if dark else (20, 20, 25)
            img = _plain_render(name, self.params.size_px, fg=fg, bg=bg, pad=rng.uniform(0.3, 0.8))
            arr = np.asarray(img).astype(np.float32)
            if k % 3 == 2:  # vertical gradient ground
                ramp = np.linspace(0.8, 1.15, arr.shape[0])[:, None, None]
                arr = np.clip(arr * ramp, 0, 255)
            img = Image.fromarray(arr.astype(np.uint8))
            if k % 4 == 3:
                shear = rng.uniform(-0.25, 0.25)
                img = img.transform(img.size, Image.AFFINE, (1, shear, -shear * img.size[1] / 2, 0, 1, 0), fillcolor=bg)
            if k >= 2:  # mild perspective: signs are seen from below and aside
                w, h = img.size
                d = rng.uniform(0.02, 0.08)
                coeffs = _perspective_coeffs(w, h, d, rng)
                img = img.transform((w, h), Image.PERSPECTIVE, coeffs, fillcolor=bg)
            if k >= 4:
                img = img.filter(ImageFilter.GaussianBlur(rng.uniform(0.5, 1.2)))
            out.append(np.asarray(img))
        return out


def _hsv(h, s, v):
    import colorsys

    return colorsys.hsv_to_rgb(h, s, v)


def _perspective_coeffs(w, h, d, rng):
    """PIL's output-to-input perspective coefficients for corners moved by up to ``d`` of the size."""
    import cv2

    src = np.array([[0, 0], [w, 0], [w, h], [0, h]], np.float32)
    dst = (src + rng.uniform(-d, d, (4, 2)) * [w, h]).astype(np.float32)
    m = cv2.getPerspectiveTransform(dst, src)
    return (m.ravel() / m[2, 2])[:8].tolist()


class DiffusersGenerator(Generator):
    """DiffusionRR priors from a text-to-image diffusion pipeline (paper IV-B: AnyText), local weights.

    Prompted as in the paper, "a sign of a store with [TEXT] written on it"
    (the Chinese prompt for CJK names). Any diffusers pipeline folder works
    (``custom_pipeline`` for community ones such as AnyText's); on a CPU it is
    slow, and weights cannot be downloaded here, so the tests run a tiny
    randomly initialised Stable Diffusion pipeline built from configs: the code
    path, not a result. Cache the priors (the recognizer does) and reuse them.
    """

    name: ClassVar[str] = "diffusers"

    class Params(Params):
        model_path: Path | None = Field(None, description="local diffusers pipeline folder")
        custom_pipeline: str | None = Field(None, description="diffusers custom/community pipeline name or path")
        prompt: str = Field("a sign of a store with {} written on it")
        prompt_cjk: str = Field("一个店铺标识，写着“{}”", description="the paper's Chinese prompt")
        images_per_name: int = Field(4, ge=1, le=32)
        steps: int = Field(20, ge=1, le=1000)
        guidance_scale: float = Field(7.5, ge=0, le=50)
        size_px: int = Field(512, ge=16, le=2048, description="image height and width (a multiple of 8)")
        seed: int = Field(0, ge=0, le=2**32 - 1)
        device: str = Field("cpu", description="cpu, cuda, cuda:0, ...")

    @functools.cached_property
    def pipeline(self):
        p = self.params
        if p.model_path is None or not Path(p.model_path).is_dir():
            raise InputError(
                f"generator.params.model_path: diffusers needs a local pipeline folder, got {p.model_path}"
            )
        try:
            import torch
            from diffusers import DiffusionPipeline
        except ImportError as err:
            raise InputError(
                f"the diffusers generator needs torch and diffusers: pip install 'sigframe[ml]' ({err})"
            ) from None
        dtype = torch.float16 if p.device.startswith("cuda") else torch.float32
        kwargs = {"dtype": dtype}
        if p.custom_pipeline:
            kwargs["custom_pipeline"] = p.custom_pipeline
        try:
            pipe = DiffusionPipeline.from_pretrained(str(p.model_path), **kwargs)
        except (OSError, ValueError) as err:
            raise InputError(f"{p.model_path}: not a diffusers pipeline folder: {err}") from None
        pipe.set_progress_bar_config(disable=True)
        return pipe.to(p.device)

    def generate(self, name: str) -> list[np.ndarray]:
        import torch

        p = self.params
        prompt = (p.prompt_cjk if _needs_cjk(name) else p.prompt).format(name)
        seed = p.seed + int(hashlib.sha1(name.encode()).hexdigest()[:6], 16)
        out = self.pipeline(
            prompt,
            num_images_per_prompt=p.images_per_name,
            num_inference_steps=p.steps,
            guidance_scale=p.guidance_scale,
            height=p.size_px,
            width=p.size_px,
            generator=torch.Generator(device=p.device).manual_seed(seed),
            output_type="np",
        )
        return [np.clip(np.asarray(img) * 255, 0, 255).astype(np.uint8) for img in out.images]


@hookimpl
def sigframe_register_components(registry) -> None:
    for cls in (FontGenerator, FolderGenerator, SynthGenerator, DiffusersGenerator):
        registry.add(cls)
