"""IRI of the ISO 8608 road classes: ``python -m benchmarks.iri_classes``.

For every class A-H, ``--seeds`` roads of ``--length`` m (the library's ISO8608 synthesis,
geometric-mean Gd(n0), 0.05 m apart) are scored by :func:`macpherson_gym.metrics.iri`, for
several band limits: the default synthesis band 0.01-10 cycles/m and the top frequencies the
envs use at 10, 20 and 30 m/s (``max_frequency_hz / speed`` = 50 Hz / v), and a higher low
end. Beside the sample mean and spread stands the closed form: a Gaussian road gives the
Golden Car a Gaussian output, so E[IRI] = sqrt(2/pi) sigma with sigma^2 the integral of
Gd(n) (2 pi n)^2 |MA(n)|^2 |hold(n)|^2 |H(2 pi i n v)|^2 over the band. Writes
``results/iri/iso8608_iri.md`` and ``.csv``.
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from benchmarks.tables import markdown, save_csv
from macpherson_gym import metrics
from macpherson_gym.iri import IRI_BASE_M, IRI_SPEED_MPS, golden_car, iri_band
from macpherson_gym.roads import ISO8608, iso8608_psd

OUT = pathlib.Path("results/iri")
DX = 0.05  # [m] profile spacing
#: (label, n_min, n_max) [cycles/m]; 50 Hz / v is the envs' top frequency at speed v
BANDS = (
    ("0.01-10", 0.01, 10.0),
    ("0.01-5 (10 m/s)", 0.01, 5.0),
    ("0.01-2.5 (20 m/s)", 0.01, 2.5),
    ("0.01-1.67 (30 m/s)", 0.01, 50.0 / 30.0),
    ("0.01-1", 0.01, 1.0),
    ("0.1-10", 0.1, 10.0),
)


def expected_iri(road_class: str, n_min: float, n_max: float, dx: float = DX) -> float:
    """Closed-form mean IRI [m/km] of an ISO 8608 Gaussian road over ``[n_min, n_max]``."""
    n = np.geomspace(n_min, n_max, 20000)
    a, b, c = golden_car()
    s = 2j * np.pi * n * IRI_SPEED_MPS
    h = np.abs(np.linalg.solve(s[:, None, None] * np.eye(4) - a, b)[:, [0, 2]] @ c[[0, 2]])
    base = max(1, int(IRI_BASE_M / dx + 0.5)) * dx
    gain2 = (2 * np.pi * n) ** 2 * (np.sinc(n * base) * np.sinc(n * dx) * h) ** 2
    sigma2 = np.trapezoid(iso8608_psd(n, road_class) * gain2, n)
    return float(1e3 * np.sqrt(2.0 / np.pi * sigma2))


def class_iri(road_class: str, n_min: float, n_max: float, seeds: int, length_m: float):
    """IRI [m/km] of ``seeds`` synthesised roads of ``length_m`` [m]."""
    x = DX * np.arange(int(length_m / DX) + 1)
    road = ISO8608(road_class, n_min=n_min, n_max=n_max)
    values = []
    for seed in range(seeds):
        z, _ = road.realize(x, 1.0, np.random.default_rng(seed), 0.005)  # 1 m/s: n_max binds
        values.append(metrics.iri(z, DX))
    return np.array(values)


def run(seeds: int, length_m: float) -> list[dict]:
    rows = []
    for c in "ABCDEFGH":
        row: dict = {"class": c}
        for i, (label, lo, hi) in enumerate(BANDS):
            v = class_iri(c, lo, hi, seeds, length_m)
            if i == 0:
                row.update(iri=v.mean(), iri_sd=v.std(ddof=1), iri_min=v.min(), iri_max=v.max(),
                           expected=expected_iri(c, lo, hi), band=iri_band(v.mean()))  # fmt: skip
            else:
                row[label] = v.mean()
        rows.append(row)
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="roads per class (20)")
    parser.add_argument("--length", type=float, default=1000.0, help="road length [m] (1000)")
    parser.add_argument("--out", type=pathlib.Path, default=OUT)
    args = parser.parse_args(argv)
    rows = run(args.seeds, args.length)
    cols = [("class", "class", ""), ("IRI [m/km]", "iri", ".2f"), ("SD", "iri_sd", ".2f"),
            ("min", "iri_min", ".2f"), ("max", "iri_max", ".2f"),
            ("closed form", "expected", ".2f"), ("band (23 CFR 490)", "band", "")]  # fmt: skip
    cols += [(f"band {label}", label, ".2f") for label, _, _ in BANDS[1:]]
    text = (
        f"IRI of ISO 8608 roads (geometric-mean Gd(n0); {args.seeds} seeds of "
        f"{args.length:g} m at {DX} m; IRI [m/km] over the synthesis band 0.01-10 cycles/m, "
        "or over the band [cycles/m] a column names; "
        "`python -m benchmarks.iri_classes`)\n\n" + markdown(rows, cols) + "\n"
    )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "iso8608_iri.md").write_text(text)
    save_csv(args.out / "iso8608_iri.csv", rows, 6)
    print(text)


if __name__ == "__main__":
    main()
