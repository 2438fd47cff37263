"""How often the Kalman alignment judges a landmark false, rightly and wrongly, on synthetic venue maps.

    python benchmarks/alignment_false_landmarks.py [--landmarks 4] [--draws 300] [--noise 2 5 8]
        [--bend 0] [--min-agreeing 3 4] [--set KEY=VALUE ...]

Each draw places ``--landmarks`` venue points uniformly in a 1000-unit map,
maps them to the world by a random rotation at 0.1 m per unit (a 100 m mall),
bends the map smoothly by ``--bend`` m (a random field of three plane waves of
100-200 m wavelength, each axis: a drawing whose corridors are stretched and
curved) and adds Gaussian noise of each ``--noise`` (m per axis: a sign's offset
from where its shop is drawn), and fits them with the ``kalman`` aligner:
"true dropped" is the share of draws where a true landmark is judged false.
Then the last landmark is replaced by a false recognition anywhere in the 100 m
square: "false caught" is the share where exactly it is judged false. With
``--set``, the aligner so configured (e.g. ``bend_std_fraction=0.05``) is
measured beside the default one. Deterministic (seed 0).
"""

from __future__ import annotations

import argparse

import numpy as np

from sigframe import default_registry


def bend_field(rng: np.random.Generator, amplitude_m: float):
    """A smooth random displacement of world points (m): three plane waves per axis, ``amplitude_m`` std."""
    k = rng.uniform(2 * np.pi / 200, 2 * np.pi / 100, (2, 3))[..., None] * _unit(rng.uniform(0, 2 * np.pi, (2, 3)))
    phase = rng.uniform(0, 2 * np.pi, (2, 3))
    a = amplitude_m * np.sqrt(2 / 3)  # three waves of amplitude a: a std of amplitude_m

    def field(xy: np.ndarray) -> np.ndarray:
        return a * np.sin(np.einsum("nd,akd->nak", xy, k) + phase).sum(axis=2)

    return field


def _unit(angle: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(angle), np.sin(angle)], axis=-1)


def rates(
    min_agreeing: int, noise_m: float, bend_m: float, landmarks: int, draws: int, params=None, seed: int = 0
) -> tuple[float, float]:
    """(true dropped, false caught) shares over ``draws`` synthetic maps."""
    rng = np.random.default_rng(seed)
    aligner = default_registry().build("aligner", "kalman", min_agreeing=min_agreeing, **(params or {}))
    true_dropped = false_caught = 0
    for _ in range(draws):
        venue = rng.uniform(0, 1000, (landmarks, 2))
        th = rng.uniform(-np.pi, np.pi)
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        world = (0.1 * venue) @ R.T
        world = world + bend_field(rng, bend_m)(world) + rng.normal(0, noise_m, (landmarks, 2))
        T = aligner.fit(venue, world, venue, world)
        true_dropped += T is not None and len(T.outliers) > 0
        world[-1] = rng.uniform(0, 100, 2)
        T = aligner.fit(venue, world, venue, world)
        false_caught += T is not None and T.outliers == (landmarks - 1,)
    return true_dropped / draws, false_caught / draws


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--landmarks", type=int, default=4)
    ap.add_argument("--draws", type=int, default=300)
    ap.add_argument("--noise", type=float, nargs="+", default=[2.0, 5.0, 8.0])
    ap.add_argument("--bend", type=float, nargs="+", default=[0.0], help="std of the map's smooth bend (m)")
    ap.add_argument("--min-agreeing", type=int, nargs="+", default=[3, 4])
    ap.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE")
    a = ap.parse_args()
    variants = {"kalman": {}}
    if a.overrides:
        variants[" ".join(a.overrides)] = {k: float(v) for k, v in (o.split("=", 1) for o in a.overrides)}
    print("| map noise (m) | bend (m) | min_agreeing | aligner | true dropped | false caught |")
    print("|---|---|---|---|---|---|")
    for noise in a.noise:
        for bend in a.bend:
            for k in a.min_agreeing:
                for label, params in variants.items():
                    dropped, caught = rates(k, noise, bend, a.landmarks, a.draws, params)
                    print(f"| {noise:g} | {bend:g} | {k} | {label} | {dropped:.1%} | {caught:.1%} |")


if __name__ == "__main__":
    main()
