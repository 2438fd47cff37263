"""Seeded shop names and distractor texts with open-world variety (Latin, CJK, mixed)."""

from __future__ import annotations

import numpy as np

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
