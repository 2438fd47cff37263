"""Open-set recognition for retrieval recognizers (beyond the paper, which assumes every sign seen is on the map).

- :func:`background_names`: names from a fixed multilingual list (``data/background_names.txt``, never a
  world's names) whose priors compete with the venue map's names: a sign of a shop off the map tends to
  look more like one of many unrelated shop names than like the few landmarks.
- :class:`Calibration`: the recognition score as a probability that the sign shows the name, a logistic
  function of the raw score s, the margin of s over the best competitor (every other map name and the
  background) and the edit similarity of the spotter's reading, rising in each (non-negative weights); and,
  where asked, falling in how confidently the reading says another name (:func:`confident_disagreement`).
  It is fitted on renders the recognizer's own generator makes of names from the background list
  (:func:`fit_calibration`: names on a pretend map, names off it, hard negatives of the pretend map's
  names), never on a benchmark or a venue, so one ``gamma_recall`` means the same everywhere.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rapidfuzz.distance import Levenshtein

from sigframe.errors import InputError
from sigframe.signage import TextEvidence, fold_name, normalise_reading

log = logging.getLogger(__name__)

BACKGROUND_FILE = Path(__file__).parent / "data" / "background_names.txt"
FIT_VERSION = 2  # bump when the fitting data or features change: cached fits are keyed by it
# How much of a name a reading must hold to be the name, or a stretch of the name must match for the reading to
# be a fragment of it (a fifth misread at most).
HOLD_MIN = 0.8


def read_names_file(path: Path) -> list[str]:
    """One name a line; blank lines and lines starting with '#' are skipped."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read the background names ({e})") from None
    names = [" ".join(line.split()) for line in lines if line.strip() and not line.lstrip().startswith("#")]
    if not names:
        raise InputError(f"{path}: no background names in it (one name a line, '#' starts a comment)")
    return list(dict.fromkeys(names))


def background_names(path: Path, count: int, exclude: Sequence[str], seed: int = 0) -> list[str]:
    """``count`` names of the list at ``path`` (seeded order), none equal or close to a name of ``exclude``:
    a background name that reads almost like a landmark (edit similarity >= 0.8) would reject its true views."""
    pool = far_from(read_names_file(path), exclude)
    order = np.random.default_rng([seed, 0xB6]).permutation(len(pool))
    return [pool[i] for i in order[:count]]


def far_from(names: Sequence[str], exclude: Sequence[str], similar: float = 0.8) -> list[str]:
    """``names`` less those within edit similarity ``similar`` of a name of ``exclude`` (spaces and case aside)."""
    taken = [fold_name(n) for n in exclude]
    return [n for n in names if all(Levenshtein.normalized_similarity(fold_name(n), t) < similar for t in taken)]


def closest_reading(texts: Sequence[tuple[str, float]], name: str) -> tuple[float, float]:
    """(edit similarity, confidence) of the reading most like ``name``, both normalised for comparison
    (:func:`~sigframe.signage.normalise_reading`); ties go to the more confident reading; (0, 0) with none."""
    target = normalise_reading(name)
    return max(
        ((Levenshtein.normalized_similarity(normalise_reading(t), target), float(c)) for t, c in texts),
        default=(0.0, 0.0),
    )


def fragment_hold(text: str, name: str) -> float:
    """How well ``name`` holds a reading as a fragment of itself (both normalised for comparison): the best edit
    similarity of the reading with one of the name's stretches of its length, where the reading is shorter
    than the name and that is ``HOLD_MIN`` or more (a fifth misread at most, so a reading of one or two glyphs
    must be in the name as it is); 0 for a reading that is no fragment. "川" of the sign 川濃, its second glyph
    lost to blur or to the view's edge, is held 1.0; "州" and "楠天軒" (of 楠天) are held 0."""
    return _held(normalise_reading(text), normalise_reading(name))


def _held(t: str, n: str) -> float:
    """:func:`fragment_hold` of a reading and a name already normalised."""
    if not 0 < len(t) < len(n):
        return 0.0
    held = max(Levenshtein.normalized_similarity(t, n[i : i + len(t)]) for i in range(len(n) - len(t) + 1))
    return held if held >= HOLD_MIN else 0.0


def confident_disagreement(texts: Sequence[tuple[str, float]], name: str) -> float:
    """How surely the reading that agrees most with ``name`` (ties go to the more confident one) says something
    else: its confidence times one less its agreement. A reading agrees as far as its edit similarity with the
    name, or, if it is a fragment of the name (:func:`fragment_hold`) and no piece of a longer reading of the
    same sign, as far as the name holds it. A sign read "居仔" at confidence 1.0 says 0.5 against the name
    鳳仔, where a blurred "居仔" at 0.3 says 0.15 and a reading of the name itself 0. A sign read "川" alone
    says nothing against 川濃 (a fragment shows less of the sign, not another name: counted at its edit
    similarity, it said 0.5 against 川濃 at its own sign), but "品" beside "品崇" is a piece of that reading
    and agrees with 廚品 at its edit similarity, 0.5, as before (a fragment left out instead let junk readings
    of a landmark's sign, "于" beside "仔" for 鳳仔, say more). No reading says nothing (0)."""
    target = normalise_reading(name)
    if not texts or not target:
        return 0.0
    readings = [(normalise_reading(t), max(0.0, min(1.0, float(c)))) for t, c in texts]

    def agreement(text: str) -> float:
        similar = Levenshtein.normalized_similarity(text, target)
        if any(len(other) > len(text) and text in other for other, _ in readings):
            return similar
        return max(similar, _held(text, target))

    agree, conf = max((agreement(t), c) for t, c in readings)
    return conf * (1.0 - agree)


@dataclass(frozen=True)
class Calibration:
    """p(name | evidence) = sigmoid(w0 + w1 s + w2 (s - best competitor) + w3 edit similarity
    [+ w4 confident disagreement]), w1..w3 >= 0 and w4 <= 0: monotone in each feature."""

    weights: tuple[float, ...]
    samples: int = 0

    def probability(self, score: float, margin: float, string: float, *disagreement: float) -> float:
        if len(disagreement) != len(self.weights) - 4:
            raise ValueError(f"a calibration of {len(self.weights) - 1} features got {3 + len(disagreement)}")
        w0, w1, w2, w3, *w4 = self.weights
        z = w0 + w1 * score + w2 * margin + w3 * string + sum(w * d for w, d in zip(w4, disagreement))
        return float(1.0 / (1.0 + np.exp(-z)))

    def to_json(self) -> dict:
        return {"weights": list(self.weights), "samples": self.samples, "version": FIT_VERSION}

    @classmethod
    def from_json(cls, doc: dict, where: str) -> Calibration:
        w = doc.get("weights")
        if doc.get("version") != FIT_VERSION or not isinstance(w, list) or len(w) not in (4, 5):
            raise ValueError(f"{where}: not a calibration of version {FIT_VERSION}")
        if not all(np.isfinite(w)) or min(w[1:4]) < 0 or (len(w) == 5 and w[4] > 0):
            raise ValueError(
                f"{where}: weights {w} are not finite, non-negative (s, margin, similarity) and "
                "non-positive (disagreement)"
            )
        return cls(tuple(float(x) for x in w), int(doc.get("samples", 0)))


def camera_like(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A prior-style render as a robot's camera sees a sign: seen askew (perspective up to about 65 deg),
    small (text 14-48 px high), blurred, noisy and JPEG-compressed, on a margin of its own ground."""
    import cv2

    h, w = img.shape[:2]
    squeeze = rng.uniform(0.0, 0.55)  # the far edge shrinks as the view turns away from head-on
    tilt = rng.uniform(-0.08, 0.08) * h
    src = np.float32([[0, 0], [w, 0], [w, h], [0, h]])
    far = h * squeeze / 2
    dst = np.float32([[0, tilt], [w * (1 - squeeze / 2), far], [w * (1 - squeeze / 2), h - far], [0, h + tilt]])
    if rng.random() < 0.5:  # the other side is the far one
        dst[:, 0] = w * (1 - squeeze / 2) - dst[:, 0]
        dst = dst[[1, 0, 3, 2]]
    border = tuple(int(c) for c in np.median(img.reshape(-1, img.shape[-1]), axis=0))
    warped = cv2.warpPerspective(
        img, cv2.getPerspectiveTransform(src, dst), (w, int(h + abs(tilt))), borderValue=border
    )
    scale = rng.uniform(14, 48) / h
    small = cv2.resize(warped, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    sigma = rng.uniform(0.0, 1.2)
    if sigma > 0.3:
        small = cv2.GaussianBlur(small, (0, 0), sigma)
    noisy = np.clip(small + rng.normal(0, rng.uniform(2, 9), small.shape), 0, 255).astype(np.uint8)
    ok, jpeg = cv2.imencode(".jpg", noisy, [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(40, 90))])
    query = cv2.imdecode(jpeg, cv2.IMREAD_UNCHANGED) if ok else noisy
    pad = max(8, query.shape[0] // 2)
    return cv2.copyMakeBorder(query, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=border)


def hard_negative(name: str, rng: np.random.Generator, words: Sequence[str]) -> str:
    """A name a recognizer can mistake for ``name``: the same chain with another word, or one character changed."""
    if any(ord(ch) > 0x2E80 for ch in name):
        chars = list(name)
        chars[int(rng.integers(len(chars)))] = str(rng.choice(list("記軒坊堂居閣館屋園行號莊")))
        return "".join(chars) if rng.random() < 0.5 else name + str(rng.choice(["小館", "分店", "快餐", "二號"]))
    return f"{name} {rng.choice(words)}"


def fit_calibration(
    make_scorer: Callable[[list[str], list[str]], Callable[[TextEvidence], dict[str, tuple[float, float, float]]]],
    describe: Callable[[np.ndarray], TextEvidence | None],
    render: Callable[[str], list[np.ndarray]],
    names: Sequence[str],
    background_count: int,
    seed: int = 0,
    map_size: int = 24,
    queries_per_name: int = 4,
) -> Calibration:
    """Fit the calibration on generated data: ``map_size`` of ``names`` on a pretend map, as many off it (half
    of them hard negatives of the map's names), ``background_count`` of the rest as the background; each
    query is a generator render (``render``) made camera-like and spotted (``describe``);
    ``make_scorer(map_names, background)(evidence)`` gives each map name's (s, margin, edit similarity) or
    (s, margin, edit similarity, confident disagreement). One sample per query, its best match: positive when
    that is the query's own name, negative otherwise (an off-map query's best match is always wrong).
    Log-loss, classes weighted equally, the weights of s, margin and similarity kept >= 0 and that of the
    disagreement <= 0 (monotone), fitted after the others with those held."""
    from scipy.optimize import minimize

    rng = np.random.default_rng([seed, 0xCA1])
    order = [names[i] for i in rng.permutation(len(names))]
    if len(order) < 2 * map_size + 1:
        raise InputError(f"calibration needs more than {2 * map_size} background names, the list has {len(order)}")
    on_map, others, rest = order[:map_size], order[map_size : 2 * map_size], order[2 * map_size :]
    words = [w for n in rest for w in n.split() if w.isascii() and len(w) > 2] or ["Express"]
    off_map = others[: map_size // 2] + [hard_negative(n, rng, words) for n in on_map[: map_size - map_size // 2]]
    background = far_from(rest, on_map + off_map)
    scorer = make_scorer(on_map, background[:background_count])
    X, y = [], []
    for name in on_map + off_map:
        images = render(name)
        for k in range(queries_per_name if images else 0):
            evidence = describe(camera_like(images[k % len(images)], rng))
            if evidence is None:
                continue
            features = scorer(evidence)
            top = max(features, key=lambda n: features[n][0])  # the decision is about the best match only
            X.append(features[top])
            y.append(float(top == name))
    width = len(X[0]) if X else 3
    X, y = np.asarray(X, float).reshape(-1, width), np.asarray(y, float)
    if y.sum() < 5 or (1 - y).sum() < 5:
        raise InputError(
            f"calibration: too few generated queries of each kind ({int(y.sum())} right best matches, "
            f"{int((1 - y).sum())} wrong): the spotter found no text in the others"
        )
    weight = np.where(y > 0, 0.5 / y.sum(), 0.5 / (1 - y).sum())
    A = np.hstack([np.ones((len(X), 1)), X])

    def loss(w):
        p = 1.0 / (1.0 + np.exp(-(A @ w)))
        nll = -np.sum(weight * (y * np.log(p + 1e-12) + (1 - y) * np.log(1 - p + 1e-12)))
        grad = A.T @ (weight * (p - y))
        return nll + 1e-4 * w[1:] @ w[1:], grad + np.r_[0.0, 2e-4 * w[1:]]

    # s, margin and similarity first; the disagreement then on top of them, the others held, so that it can
    # only lower a match's probability (left free, it took over the similarity's part and let doubtful
    # readings of other names through on their margin alone)
    bounds = [(None, None)] + [(0, None)] * 3 + [(0, 0)] * (width - 3)
    w = minimize(loss, np.zeros(width + 1), jac=True, method="L-BFGS-B", bounds=bounds).x
    if width > 3:
        bounds = [(v, v) for v in w[:4]] + [(None, 0)] * (width - 3)
        w = minimize(loss, w, jac=True, method="L-BFGS-B", bounds=bounds).x
    log.info("recognition calibration fitted on %d pairs (%d true): weights %s", len(y), int(y.sum()), w)
    return Calibration(tuple(float(v) for v in w), len(y))


def cached_calibration(key_parts: Sequence[str], fit: Callable[[], Calibration]) -> Calibration:
    """The fit for these inputs from the cache, else fitted and stored."""
    from sigframe.cache import cache_dir, cached_file

    key = hashlib.sha256("|".join([*key_parts, str(FIT_VERSION)]).encode()).hexdigest()[:32]
    path = cache_dir() / "calibration" / f"{key}.json"
    made: list[Calibration] = []

    def build(tmp: Path) -> None:
        made.append(fit())
        tmp.write_text(json.dumps(made[0].to_json()), encoding="utf-8")

    def validate(p: Path) -> None:
        Calibration.from_json(json.loads(p.read_text(encoding="utf-8")), str(p))

    cached_file(path, build, validate, "recognition calibration")
    return made[0] if made else Calibration.from_json(json.loads(path.read_text(encoding="utf-8")), str(path))
