"""Write the shipped measured-like profile: ``python -m benchmarks.make_profile``.

``macpherson_gym/data/measured_like_600m.csv`` is *synthetic*, not a measurement: made here,
released under CC0-1.0 with the project. It imitates what a profiler records on a worn road:

* the roughness of an ISO 8608 class-B road (geometric-mean Gd(n0), 0.01-5 cycles/m), made
  non-stationary as in the Laplace model of Johannesson & Rychlik (Int. J. Vehicle Design,
  2014; "Modelling of road profiles using roughness indicators", Chalmers preprint 2012:11):
  the variance changes from one 25 m section to the next, drawn from a gamma distribution
  (shape 2, mean 1), the envelope interpolated smoothly between section centres;
* a grade of 1.5 % and a 600 m vertical curve of 2 m (what the reader's high-pass removes);
* a patch 4 m long, 10 mm proud, at 210 m (0.1 m ramps), and a pothole 25 mm deep and
  0.6 m long at 400 m;
* rounded to 0.01 mm, samples 0.1 m apart (as profilers commonly report), seed 8608.
"""

from __future__ import annotations

import pathlib

import numpy as np

from macpherson_gym.roads import ISO8608, Pothole, Step

OUT = pathlib.Path("macpherson_gym/data/measured_like_600m.csv")
DX, LENGTH, SEED = 0.1, 600.0, 8608  # [m], [m], -
SECTION_M = 25.0  # [m]


def profile() -> tuple[np.ndarray, np.ndarray]:
    """Distances [m] and elevations [m] of the measured-like profile."""
    rng = np.random.default_rng(SEED)
    x = DX * np.arange(int(round(LENGTH / DX)) + 1)
    rough, _ = ISO8608("B", n_max=5.0).realize(x, 1.0, rng, 0.005)
    centres = np.arange(SECTION_M / 2, LENGTH + SECTION_M, SECTION_M)
    variance = rng.gamma(2.0, 0.5, centres.size)  # mean 1
    rough = rough * np.sqrt(np.interp(x, centres, variance))
    patch_up, _ = Step(0.010, 210.0, 0.1).realize(x, 1.0, rng, 0.0)
    patch_down, _ = Step(-0.010, 214.0, 0.1).realize(x, 1.0, rng, 0.0)
    hole, _ = Pothole(0.025, 0.6, 400.0).realize(x, 1.0, rng, 0.0)
    grade = 0.015 * x + 2.0 * np.sin(np.pi * x / LENGTH)
    return x, np.round(100.0 + grade + rough + patch_up + patch_down + hole, 5)


def main() -> None:
    x, z = profile()
    head = [f"# {line}" for line in __doc__.strip().splitlines()[2:]]
    rows = [f"{a:.1f},{b:.5f}" for a, b in zip(x, z, strict=True)]
    lines = [*head, "distance_m,elevation_m", *rows]
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT} ({x.size} samples)")


if __name__ == "__main__":
    main()
