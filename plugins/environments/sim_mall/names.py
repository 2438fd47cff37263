"""Seeded shop names and distractor texts with open-world variety (Latin, CJK, mixed)."""

from __future__ import annotations

import numpy as np

from sigframe.signage import fold_name

_LATIN_ONSETS = [
    "b",
    "br",
    "c",
    "ch",
    "d",
    "f",
    "g",
    "gr",
    "k",
    "l",
    "m",
    "n",
    "p",
    "pl",
    "r",
    "s",
    "st",
    "t",
    "tr",
    "v",
    "z",
]
_LATIN_VOWELS = ["a", "e", "i", "o", "u", "ai", "ea", "io", "ou"]
_LATIN_CODAS = ["", "", "n", "r", "s", "x", "l", "m", "tt", "ck"]
_LATIN_SUFFIX = ["", "", " Café", " & Co", " Bistro", " Kitchen", " Store", " Market", " House", " Bakery"]
# Characters common in Hong Kong / Taiwan shop names (the paper's venues).
_CJK = list(
    "泰潮川濃樂膳大快活譚仔楠天華御結梨滿園三木屋仙葉十和田金龍鳳香港茶餐廳麵家味道館小廚房海鮮粥品甜點心坊記軒閣居堂"
)
_EN_WORDS = ["Golden", "Dragon", "Lotus", "Jade", "Harbour", "Bamboo", "Lucky", "Silk", "Peak", "Pearl"]

DISTRACTOR_TEXTS = [
    "SALE 50% OFF",
    "NEW ARRIVALS",
    "OPEN 10:00-22:00",
    "EXIT",
    "出口",
    "營業時間 11:00-21:30",
    "WELCOME",
    "TAKE AWAY",
    "本日推薦",
    "限時優惠",
    "いらっしゃいませ",
    "期間限定",
    "어서 오세요",
    "영업중",
    "FREE WIFI",
    "CASHIER",
    "DIRECTORY",
    "LIFT",
    "洗手間 TOILETS",
    "PUSH",
    "No Smoking 禁止吸煙",
]


def latin_name(rng: np.random.Generator) -> str:
    word = "".join(
        rng.choice(_LATIN_ONSETS) + rng.choice(_LATIN_VOWELS) + rng.choice(_LATIN_CODAS)
        for _ in range(int(rng.integers(1, 3)))
    )
    return word.capitalize() + str(rng.choice(_LATIN_SUFFIX))


def cjk_name(rng: np.random.Generator) -> str:
    return "".join(rng.choice(_CJK, size=int(rng.integers(2, 4)), replace=False))


def shop_names(rng: np.random.Generator, n: int) -> list[str]:
    """``n`` distinct names: about half Latin, a third CJK, the rest mixed English words."""
    names: list[str] = []
    while len(names) < n:
        r = rng.random()
        if r < 0.5:
            name = latin_name(rng)
        elif r < 0.85:
            name = cjk_name(rng)
        else:
            name = f"{rng.choice(_EN_WORDS)} {latin_name(rng).split()[0]}"
        if name not in names:
            names.append(name)
    return names


def name_pool(path=None) -> dict:
    """The repo's pool of names for shops off the venue map (``data/shop_names_hk.json``)."""
    import json
    from pathlib import Path

    path = Path(path) if path is not None else Path(__file__).parent / "data" / "shop_names_hk.json"
    return json.loads(path.read_text(encoding="utf-8"))


def _is_cjk(text: str) -> bool:
    return any(ord(ch) > 0x2E80 for ch in text)


def hard_negatives(landmarks: list[str], rng: np.random.Generator, pool: dict) -> list[str]:
    """Names a recognizer can confuse with a landmark: the same chain with another suffix (Latin), a name sharing
    its characters (CJK: a landmark character with pool characters, or the landmark with a suffix)."""
    out = []
    cjk_chars = sorted({ch for name in pool["cjk"] for ch in name})
    for name in landmarks:
        if _is_cjk(name):
            if rng.random() < 0.5:
                out.append(name + str(rng.choice(pool["cjk_suffixes"])))
            else:
                keep = str(rng.choice(list(name)))
                out.append(keep + "".join(rng.choice(cjk_chars, size=max(1, len(name) - 1))))
        else:
            out.append(name + str(rng.choice(pool["suffixes"])))
    return out


def offmap_names(
    landmarks: list[str],
    n: int,
    rng: np.random.Generator,
    cjk_share: float = 0.5,
    hard: int | None = None,
    pool: dict | None = None,
) -> list[str]:
    """``n`` distinct names for shops the venue map does not show, never one of ``landmarks``.

    ``hard`` of them (default: about one per two landmarks) are hard negatives of the landmarks; the rest come
    from the pool, ``cjk_share`` of them CJK, then from the seeded syllable generator once the pool runs out."""
    pool = pool or name_pool()
    taken = {fold_name(x) for x in landmarks}
    out: list[str] = []

    def add(name: str) -> None:
        if fold_name(name) not in taken and len(out) < n:
            taken.add(fold_name(name))
            out.append(name)

    hard = max(1, len(landmarks) // 2) if hard is None else hard
    for name in hard_negatives([str(x) for x in rng.permutation(landmarks)][:hard], rng, pool) if landmarks else []:
        add(name)
    cjk = list(rng.permutation(pool["cjk"]))
    latin = list(rng.permutation(pool["latin"]))
    while len(out) < n and (cjk or latin):
        source = cjk if (rng.random() < cjk_share and cjk) or not latin else latin
        add(str(source.pop()))
    while len(out) < n:
        add(latin_name(rng) if rng.random() > cjk_share else cjk_name(rng))
    return [str(name) for name in rng.permutation(out)]
