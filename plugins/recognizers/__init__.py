"""Recognizers (paper IV-B, Eq. 1; Table II): retrieval (DiffusionRR, FontRR, ...), OCR + edit distance, CLIP."""

from __future__ import annotations

import logging
import unicodedata
from collections.abc import Collection, Sequence
from typing import ClassVar

import numpy as np
from pydantic import Field
from rapidfuzz.distance import Levenshtein

from sigframe import hookimpl
from sigframe.components import Generator, Recognizer, Spotter
from sigframe.errors import InputError
from sigframe.signage import Match, PriorPool, TextEvidence, restrict, top_k

log = logging.getLogger(__name__)


class RetrievalRecognizer(Recognizer):
    """Text instance retrieval: cosine similarity to the prior features pool (paper IV-B, Eq. 1).

    s_phi(o_t, o'_j) = cos(phi(o_t), phi(o'_j)); a name's score is its best prior.
    With a ``folder``/``diffusers`` generator this is DiffusionRR, with ``font``
    FontRR (Table II). ``evidence`` chooses the feature: the spotter's latent
    sequence features (``visual``, the paper's), its soft bag of characters
    (``chars``), or their mean (``visual+chars``); ``string_weight`` blends in
    the normalised edit similarity of the spotter's reading (beyond the paper).
    """

    name: ClassVar[str] = "retrieval"

    class Params(Recognizer.Params):
        evidence: str = Field("visual", pattern="^(visual|chars|visual\\+chars)$")
        string_weight: float = Field(0.0, ge=0, le=1, description="weight of edit similarity to the OCR string")
        use_cache: bool = Field(True, description="cache prior features on disk")

    pool: PriorPool | None = None

    def prepare(self, names: Sequence[str], spotter: Spotter | None, generator: Generator | None) -> None:
        if spotter is None or generator is None:
            raise InputError("retrieval recognizer needs a spotter and a generator section in the config")
        self.pool = PriorPool.build(names, spotter, generator, use_cache=self.params.use_cache)
        missing = [n for n in names if n not in self.pool.entries]
        if missing:
            log.warning("names without priors (never recognised): %s", ", ".join(missing))

    def rank(self, evidence: TextEvidence, candidates: Collection[str] | None = None) -> list[Match]:
        if self.pool is None:
            raise RuntimeError("call prepare() before rank()")
        p = self.params
        scores = {}
        for name in restrict(self.pool.names, candidates):
            entry = self.pool.entries[name]
            visual = float(np.max(entry.features @ evidence.feature))
            if p.evidence == "visual" or evidence.char_probs is None:
                s = visual
            else:
                chars = float(np.max(entry.char_probs @ evidence.char_probs))
                s = chars if p.evidence == "chars" else 0.5 * (visual + chars)
            if p.string_weight > 0:
                s = (1 - p.string_weight) * s + p.string_weight * _string_similarity(evidence, name)
            scores[name] = s
        return top_k(scores, len(scores))


def _normalise(text: str) -> str:
    text = unicodedata.normalize("NFKC", text)
    return (
        "".join(ch for ch in unicodedata.normalize("NFKD", text) if not unicodedata.combining(ch))
        .casefold()
        .replace(" ", "")
    )


def _string_similarity(evidence: TextEvidence, name: str) -> float:
    target = _normalise(name)
    return max((Levenshtein.normalized_similarity(_normalise(t), target) for t, _ in evidence.texts), default=0.0)


class OcrEditRecognizer(Recognizer):
    """OCR baseline (Table II, 'ESTextSpotter'): the spotter's string vs each name by normalised Levenshtein.

    Score = 1 - edit distance / max length, after Unicode normalisation,
    case folding and removing spaces, best over the instance's readings.
    """

    name: ClassVar[str] = "ocr-edit"

    class Params(Recognizer.Params):
        pass

    names: list[str] | None = None

    def prepare(self, names: Sequence[str], spotter: Spotter | None, generator: Generator | None) -> None:
        self.names = list(dict.fromkeys(names))

    def rank(self, evidence: TextEvidence, candidates: Collection[str] | None = None) -> list[Match]:
        if self.names is None:
            raise RuntimeError("call prepare() before rank()")
        names = restrict(self.names, candidates)
        return top_k({n: _string_similarity(evidence, n) for n in names}, len(names))


@hookimpl
def sigframe_register_components(registry) -> None:
    from .clip import ChineseClipRecognizer, ClipRecognizer

    for cls in (RetrievalRecognizer, OcrEditRecognizer, ClipRecognizer, ChineseClipRecognizer):
        registry.add(cls)
