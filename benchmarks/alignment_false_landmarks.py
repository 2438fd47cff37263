"""How often the Kalman alignment judges a landmark false, rightly and wrongly, on synthetic venue maps.

    python benchmarks/alignment_false_landmarks.py [--landmarks 4] [--draws 300] [--noise 2 5 8] [--min-agreeing 3 4]

Each draw places ``--landmarks`` venue points uniformly in a 1000-unit map,
maps them to the world by a random rotation at 0.1 m per unit (a 100 m mall)
plus Gaussian noise of each ``--noise`` (m per axis: the venue map's
distortion), and fits them with the ``kalman`` aligner: "true dropped" is the
share of draws where a true landmark is judged false. Then the last landmark
is replaced by a false recognition anywhere in the 100 m square: "false
caught" is the share where exactly it is judged false. Deterministic (seed 0).
"""

from __future__ import annotations

import argparse

import numpy as np

from sigframe import default_registry


def rates(min_agreeing: int, noise_m: float, landmarks: int, draws: int, seed: int = 0) -> tuple[float, float]:
    """(true dropped, false caught) shares over ``draws`` synthetic maps."""
    rng = np.random.default_rng(seed)
    aligner = default_registry().build("aligner", "kalman", min_agreeing=min_agreeing)
    true_dropped = false_caught = 0
    for _ in range(draws):
        venue = rng.uniform(0, 1000, (landmarks, 2))
        th = rng.uniform(-np.pi, np.pi)
        R = np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])
        world = (0.1 * venue) @ R.T + rng.normal(0, noise_m, (landmarks, 2))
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
    ap.add_argument("--min-agreeing", type=int, nargs="+", default=[3, 4])
    a = ap.parse_args()
    print("| map noise (m) | min_agreeing | true dropped | false caught |")
    print("|---|---|---|---|")
    for noise in a.noise:
        for k in a.min_agreeing:
            dropped, caught = rates(k, noise, a.landmarks, a.draws)
            print(f"| {noise:g} | {k} | {dropped:.1%} | {caught:.1%} |")


if __name__ == "__main__":
    main()
