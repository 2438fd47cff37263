"""Recognizers (paper IV-B, Eq. 1; Table II): retrieval (DiffusionRR, FontRR, ...), OCR + edit distance, CLIP."""

from __future__ import annotations

import itertools
import logging
from collections.abc import Collection, Sequence
from pathlib import Path
from typing import ClassVar

import numpy as np
from pydantic import Field
from rapidfuzz import fuzz

from sigframe import hookimpl
from sigframe.components import Generator, Recognizer, Spotter
from sigframe.errors import InputError
from sigframe.registry import content_digest
from sigframe.signage import Match, PriorPool, TextEvidence, normalise_reading, restrict, top_k

from .open_set import (
    BACKGROUND_FILE,
    HOLD_MIN,
    Calibration,
    background_names,
    cached_calibration,
    closest_reading,
    confident_disagreement,
    fit_calibration,
    read_names_file,
)

log = logging.getLogger(__name__)


class RetrievalRecognizer(Recognizer):
    """Text instance retrieval: cosine similarity to the prior features pool (paper IV-B, Eq. 1).

    s_phi(o_t, o'_j) = cos(phi(o_t), phi(o'_j)); a name's score is its best prior.
    With a ``folder``/``diffusers`` generator this is DiffusionRR, with ``font``
    FontRR (Table II). ``evidence`` chooses the feature: the spotter's latent
    sequence features (``visual``, the paper's), its soft bag of characters
    (``chars``), or their mean (``visual+chars``); ``string_weight`` blends in
    the normalised edit similarity of the spotter's reading (beyond the paper).

    Open set (beyond the paper; :mod:`.open_set`): ``background`` names of a
    fixed multilingual list get priors too and compete with the map's names; a
    map name that loses to one of them is not a match. ``calibrated`` turns the
    score into a probability (logistic in s, its margin over the best competitor
    and the reading's edit similarity, fitted on the generator's renders of
    background names), so ``gamma_recall`` is a probability threshold; with
    ``reading_disagreement`` it also falls as the reading closest to the name
    more confidently says another one (a sign read "居仔" at confidence 1.0 is
    not the landmark 鳳仔, however well its glyphs match); a fragment of the
    name ("川" of 川濃) read alone says nothing against it.
    ``surplus_max`` rejects a name whose sign reads it whole with more text on
    the same line (another shop of the chain).
    """

    name: ClassVar[str] = "retrieval"

    class Params(Recognizer.Params):
        evidence: str = Field("visual", pattern="^(visual|chars|visual\\+chars)$")
        string_weight: float = Field(0.0, ge=0, le=1, description="weight of edit similarity to the OCR string")
        use_cache: bool = Field(True, description="cache prior features on disk")
        background: int = Field(
            0,
            ge=0,
            le=5000,
            description="open set: this many names of the background list compete with the map's names "
            "(0: the closed set of the paper)",
        )
        background_names: Path | None = Field(
            None, description="the background list, one name a line (default: the shipped multilingual list)"
        )
        calibrated: bool = Field(
            False,
            description="score = calibrated probability that the sign shows the name (gamma_recall is then a "
            "probability); fitted once per spotter, generator and background on generated renders, cached",
        )
        reading_disagreement: bool = Field(
            False,
            description="calibrated: a fourth feature, how confidently the reading closest to the name says "
            "another (its confidence times one less its edit similarity; a fragment of the name read alone "
            "agrees with it), weighed <= 0 by a fit after the other three, with them held, so it only lowers a match's "
            "probability (beyond the paper)",
        )
        surplus_max: float | None = Field(
            None,
            gt=0,
            le=1,
            description="reject a name when this much of the sign's readings is text beyond the name they hold "
            "whole (:func:`surplus_text`; a sign reading 'Zara Home' has 0.5 beyond 'Zara', and is another shop); "
            "none: no such test (beyond the paper)",
        )

    pool: PriorPool | None = None
    background_pool: PriorPool | None = None
    calibration: Calibration | None = None

    def prepare(self, names: Sequence[str], spotter: Spotter | None, generator: Generator | None) -> None:
        if spotter is None or generator is None:
            raise InputError("retrieval recognizer needs a spotter and a generator section in the config")
        p = self.params
        self.pool = PriorPool.build(names, spotter, generator, use_cache=p.use_cache)
        missing = [n for n in names if n not in self.pool.entries]
        if missing:
            log.warning("names without priors (never recognised): %s", ", ".join(missing))
        path = p.background_names or BACKGROUND_FILE
        self.background_pool = None
        if p.background:
            self.background_pool = self._pool(background_names(path, p.background, names), spotter, generator)
        if p.calibrated:
            self.calibration = cached_calibration(
                [
                    spotter.fingerprint(),
                    generator.fingerprint(),
                    repr(p.evidence),
                    repr(p.string_weight),
                    str(p.background),
                    *(["disagreement after the rest, lone fragments agreeing"] if p.reading_disagreement else []),
                    content_digest(path),
                ],
                lambda: fit_calibration(
                    lambda on, bg: (
                        _Scorer(self._pool(on, spotter, generator), self._pool(bg, spotter, generator), p).features
                    ),
                    lambda img: _main_evidence(spotter, img),
                    generator.generate,
                    read_names_file(path),
                    p.background,
                ),
            )

    def _pool(self, names: Sequence[str], spotter: Spotter, generator: Generator) -> PriorPool | None:
        return PriorPool.build(names, spotter, generator, use_cache=self.params.use_cache) if names else None

    def rank(self, evidence: TextEvidence, candidates: Collection[str] | None = None) -> list[Match]:
        if self.pool is None:
            raise RuntimeError("call prepare() before rank()")
        names = restrict(self.pool.names, candidates)
        scorer = _Scorer(self.pool, self.background_pool, self.params)
        if self.calibration is not None:
            features = scorer.features(evidence)
            scores = {n: self.calibration.probability(*features[n]) for n in names}
        else:
            scores = scorer.scores(self.pool, evidence, names)
            if self.background_pool is not None:  # a map name that loses to a background name is no match
                beaten = scorer.best_background(evidence)
                scores = {n: s for n, s in scores.items() if s > beaten}
        if self.params.surplus_max is not None:
            limit = self.params.surplus_max
            scores = {n: s for n, s in scores.items() if surplus_text(evidence, n) < limit}
        return top_k(scores, len(names))


class _Scorer:
    """Raw retrieval scores of a map pool and a background pool, and the calibration's features."""

    def __init__(self, pool: PriorPool, background: PriorPool | None, params: RetrievalRecognizer.Params) -> None:
        self.pool, self.background, self.params = pool, background, params

    def scores(
        self,
        pool: PriorPool,
        evidence: TextEvidence,
        names: Sequence[str] | None = None,
        strings: dict[str, float] | None = None,
    ) -> dict[str, float]:
        """Raw scores of ``names`` (default: every name of ``pool``); ``strings``: their edit similarities with
        the readings, where the caller has them."""
        p = self.params
        out = {}
        for name in pool.entries if names is None else names:
            entry = pool.entries[name]
            visual = float(np.max(entry.features @ evidence.feature))
            if p.evidence == "visual" or evidence.char_probs is None:
                s = visual
            else:
                chars = float(np.max(entry.char_probs @ evidence.char_probs))
                s = chars if p.evidence == "chars" else 0.5 * (visual + chars)
            if p.string_weight > 0:
                similar = strings[name] if strings is not None else _string_similarity(evidence, name)
                s = (1 - p.string_weight) * s + p.string_weight * similar
            out[name] = s
        return out

    def best_background(self, evidence: TextEvidence) -> float:
        return max(self.scores(self.background, evidence).values()) if self.background else -1.0

    def features(self, evidence: TextEvidence) -> dict[str, tuple[float, ...]]:
        """Per map name: (s, s - the best other map or background name, edit similarity of the reading), and
        with ``reading_disagreement`` the reading's :func:`confident_disagreement` with the name."""
        strings = {name: _string_similarity(evidence, name) for name in self.pool.entries}
        raw = self.scores(self.pool, evidence, strings=strings)
        best = max(raw, key=raw.get)
        runner_up = max((s for n, s in raw.items() if n != best), default=-1.0)
        background = self.best_background(evidence)
        disagree = self.params.reading_disagreement
        return {
            name: (
                s,
                s - max(runner_up if name == best else raw[best], background),
                strings[name],
                *((confident_disagreement(evidence.texts, name),) if disagree else ()),
            )
            for name, s in raw.items()
        }


def _main_evidence(spotter: Spotter, img: np.ndarray) -> TextEvidence | None:
    """The evidence of an image's largest text region (a calibration query), None if it has none."""
    regions = spotter.spot(np.ascontiguousarray(img))
    return TextEvidence.of(max(regions, key=lambda r: r.area)) if regions else None


def _string_similarity(evidence: TextEvidence, name: str) -> float:
    return closest_reading(evidence.texts, name)[0]


def surplus_text(evidence: TextEvidence, name: str) -> float:
    """How much of the readings is text beyond ``name`` where they hold it: for a reading t of the name n
    (normalised as for edit similarity, runs of one character counted once), (|t| - |n|) / |t| times how well
    n appears within t (rapidfuzz's partial ratio, "held"); the mean over the readings that show n's line,
    weighted by their confidence times held. "Zara Home" for the name "Zara" gives 0.5; "Zara", a misread
    "Zaro" and a stutter "ZZara" (the spotter reading a glyph twice, as it does large CJK ones) give 0.

    A reading longer than n shows its line as far as it holds n, and one of n's length does when it is n
    (``HOLD_MIN`` of it or more). The others say nothing about what follows the name and are left out: a
    fragment ("天" of the sign 楠天軒, seen cut at a view's edge), another text of n's length, or another
    sign's text merged into the instance ("No Smoking 禁止吸煙"). Counted as no surplus, they diluted the
    mean of a fused instance's readings below the limit, and 楠天 was taken on 楠天軒's sign. A single
    reading's surplus does not depend on the weighting, so single views score as they did."""
    target = _single_runs(normalise_reading(name))
    if not target:
        return 0.0
    total = weight = 0.0
    for text, conf in evidence.texts:
        t = _single_runs(normalise_reading(text))
        if len(t) < len(target):
            continue
        held = fuzz.partial_ratio(target, t) / 100.0
        if len(t) == len(target) and held < HOLD_MIN:
            continue
        w = max(float(conf), 1e-6) * held
        total += w * (len(t) - len(target)) / len(t) * held
        weight += w
    return total / weight if weight else 0.0


def _single_runs(text: str) -> str:
    return "".join(ch for ch, _ in itertools.groupby(text))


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
