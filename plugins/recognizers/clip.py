"""CLIP and Chinese-CLIP recognizers (Table II baselines): text-to-image similarity, local weights only."""

from __future__ import annotations

from collections.abc import Collection, Sequence
from pathlib import Path
from typing import ClassVar

import numpy as np
from pydantic import Field

from sigframe.components import Generator, Recognizer, Spotter
from sigframe.errors import InputError
from sigframe.signage import Match, TextEvidence, restrict, top_k


class ClipRecognizer(Recognizer):
    """CLIP (Radford et al. 2021): cosine between the region's image and "a sign of a store with [TEXT] written on it".

    Table II's first baseline. Weights load from a local transformers folder
    (``model_path``); none can be downloaded here, so the tests use a tiny
    randomly initialised model built from a config: they exercise the code
    path, and its numbers are not results. Needs the spotter's region crops.
    """

    name: ClassVar[str] = "clip"
    model_class: ClassVar[str] = "CLIPModel"
    processor_class: ClassVar[str] = "CLIPProcessor"

    class Params(Recognizer.Params):
        model_path: Path | None = Field(
            None, description="local transformers model folder (config, weights, processor)"
        )
        prompt: str = Field("a sign of a store with {} written on it", description="the paper's prompt")

    def prepare(self, names: Sequence[str], spotter: Spotter | None, generator: Generator | None) -> None:
        path = self.params.model_path
        if path is None or not Path(path).is_dir():
            raise InputError(
                f"recognizer.params.model_path: {self.name} needs a local model folder, got {path} "
                "(weights cannot be downloaded here)"
            )
        try:
            import torch
            import transformers
        except ImportError as err:
            raise InputError(f"{self.name} needs torch and transformers: pip install 'sigframe[ml]' ({err})") from None
        try:
            self.model = getattr(transformers, self.model_class).from_pretrained(str(path)).eval()
            self.processor = getattr(transformers, self.processor_class).from_pretrained(str(path))
        except (OSError, ValueError) as err:
            raise InputError(f"{path}: not a {self.model_class} folder: {err}") from None
        self._torch = torch
        self.names = list(dict.fromkeys(names))
        with torch.no_grad():
            tokens = self.processor(
                text=[self.params.prompt.format(n) for n in self.names], return_tensors="pt", padding=True
            )
            emb = _features(self.model.get_text_features(**tokens))
        self.text_emb = torch.nn.functional.normalize(emb, dim=-1).numpy()

    def embed_image(self, rgb: np.ndarray) -> np.ndarray:
        with self._torch.no_grad():
            emb = _features(self.model.get_image_features(**self.processor(images=[rgb], return_tensors="pt")))
        return self._torch.nn.functional.normalize(emb, dim=-1).numpy()[0]

    def rank(self, evidence: TextEvidence, candidates: Collection[str] | None = None) -> list[Match]:
        if not hasattr(self, "text_emb"):
            raise RuntimeError("call prepare() before rank()")
        if evidence.crop is None:
            raise InputError(f"{self.name} needs the region's image: use a spotter that keeps crops (ppocr)")
        image = self.embed_image(evidence.crop)
        index = {n: i for i, n in enumerate(self.names)}
        return top_k(
            {n: float(self.text_emb[index[n]] @ image) for n in restrict(self.names, candidates)}, len(self.names)
        )


class ChineseClipRecognizer(ClipRecognizer):
    """Chinese-CLIP (Yang et al. 2022), Table II's second baseline, with the paper's Chinese prompt."""

    name: ClassVar[str] = "chinese-clip"
    model_class: ClassVar[str] = "ChineseCLIPModel"
    processor_class: ClassVar[str] = "ChineseCLIPProcessor"

    class Params(ClipRecognizer.Params):
        prompt: str = Field("一个店铺标识，写着“{}”", description="the paper's Chinese prompt")


def _features(out):
    """transformers 4 returns the projected embeddings; 5 wraps them in pooler_output."""
    return out if hasattr(out, "shape") else out.pooler_output
