"""Validation of the McPherson model: MuJoCo, the equivalent quarter car and the linearisation.

``python -m benchmarks.validation`` writes CSV, Markdown (``validation.md``) and PNG files to
``results/validation/`` and prints the Markdown:

1. kinematic sweep, chassis fixed, wheel centre driven over +-0.1 m: camber, track change and
   strut length of the closed form against MuJoCo;
2. the paper's dynamic cases (preset ``hurel2013``): peak and 2 % settling time of body
   displacement and acceleration for our model, MuJoCo and the equivalent quarter car, RMS
   differences of the time histories, settling-time sensitivity, peak component loads;
3. what MuJoCo's soft constraints and the integrators cost;
4. the equivalent quarter car's numbers;
5. frequency responses of the linearised models with fixed feedback gains, and the invariant
   points with and without tyre damping;
6. nonlinear against linearised response for growing bump heights.

Only the full run writes ``results/validation/`` (the committed results); ``--quick`` writes
``runs/validation-quick/`` (git-ignored) unless ``--out`` says otherwise, and refuses an
``--out`` inside ``results/``. The CSV files hold the digits the runs' accuracy supports
(:mod:`benchmarks.validation_digits`), so a rerun rewrites them byte for byte.
"""

from __future__ import annotations

import argparse
import pathlib

import numpy as np

from macpherson_gym.models import mcpherson

from . import validation_cases as vc
from . import validation_mujoco as vm
from . import validation_plots as plots
from .tables import markdown, save_csv
from .validation_digits import rounded_rows
from .validation_sections import (
    equivalent_section,
    frequency_section,
    linearity_section,
    settings_section,
)

__all__ = ["main", "kinematics_section", "dynamics_section"]

OUT = pathlib.Path("results/validation")  # the full run only
QUICK_OUT = pathlib.Path("runs/validation-quick")  # --quick (runs/ is git-ignored)
REPO = pathlib.Path(__file__).resolve().parents[1]
TRAVEL_M = np.linspace(-0.1, 0.1, 41)  # [m] kinematic sweep
KINEMATIC_KEYS = {
    "camber_deg": ("deg", 1.0),
    "track_change_m": ("mm", 1e3),
    "strut_length_change_m": ("mm", 1e3),
}


def kinematics_section(params: mcpherson.McPhersonParams, out: pathlib.Path) -> str:
    """Kinematic sweep: closed form against MuJoCo at MuJoCo's sampled travel."""
    mj = vm.kinematic_sweep(params, TRAVEL_M)
    ours = mcpherson.kinematics(mj["suspension_travel_m"], params)
    rows = [
        {"travel_m": t}
        | {f"ours_{k}": ours[k][i] for k in KINEMATIC_KEYS}
        | {f"mujoco_{k}": mj[k][i] for k in KINEMATIC_KEYS}
        | {"constraint_violation_m": mj["constraint_violation_m"][i]}
        for i, t in enumerate(mj["suspension_travel_m"])
    ]
    save_csv(out / "kinematics.csv", rows)
    plots.kinematics_figure(ours, mj, out / "kinematics.png")
    summary = [
        {
            "quantity": k,
            "unit": u,
            "min": s * ours[k].min(),
            "max": s * ours[k].max(),
            "diff": s * np.max(np.abs(ours[k] - mj[k])),
        }
        for k, (u, s) in KINEMATIC_KEYS.items()
    ]
    viol = np.max(np.abs(mj["constraint_violation_m"]))
    return "\n".join(
        [
            "## 1. Kinematics (chassis fixed, wheel centre driven over +-0.1 m, 41 points)",
            "",
            markdown(
                summary,
                [
                    ("quantity", "quantity", ""),
                    ("unit", "unit", ""),
                    ("ours: min", "min", ".4f"),
                    ("ours: max", "max", ".4f"),
                    ("max abs(MuJoCo - ours)", "diff", ".2e"),
                ],
            ),
            "",
            f"Largest arm-tendon length error in MuJoCo over the sweep: {viol:.1e} m "
            "(the rig loads the linkage with nothing but the driving spring, which is relaxed at "
            "each sample). Target 0.05 deg and 0.5 mm. Figure: `kinematics.png`.",
        ]
    )


EVENT_COLUMNS = [
    ("case", "case", ""),
    ("model", "model", ""),
    ("peak", "peak", ".4g"),
    ("max", "max", ".4g"),
    ("min", "min", ".4g"),
    ("peak diff [%]", "peak_diff_pct", "+.3f"),
    ("settling [s]", "settling_s", ".3f"),
    ("band 2.2-1.8 % [s]", "band_range", ""),
    ("settling diff [%]", "settling_diff_pct", "+.3f"),
    ("RMS diff [%]", "rms_diff_pct", ".3f"),
]


LOAD_EXTREMES = ("ours_max", "ours_min", "mujoco_max", "mujoco_min")


def dynamics_section(
    params: mcpherson.McPhersonParams, out: pathlib.Path, cases: tuple[vc.Case, ...] = vc.CASES
) -> str:
    """The paper's cases with three models; tables of metrics and peak loads."""
    all_runs, rows, loads = {}, [], []
    for case in cases:
        runs = vc.run_case(case, params)
        all_runs[case.name] = runs
        rows += vc.compare(runs, case)
        loads += vc.load_rows(runs, case)
    for r in rows:
        r["band_range"] = f"{r['settling_2.2pct_s']:.2f}-{r['settling_1.8pct_s']:.2f}"
    save_csv(out / "events.csv", rounded_rows(rows, vc.DIFF_KEYS))
    load_size = {"max_abs_diff": lambda r: max(abs(r[k]) for k in LOAD_EXTREMES)}
    save_csv(out / "loads.csv", rounded_rows(loads, ("max_abs_diff_pct_of_range",), load_size))
    plots.events_figure(all_runs, cases, out / "events.png")
    plots.loads_figure(all_runs[cases[-1].name], cases[-1].name, out / "loads.png")
    viol = max(np.max(np.abs(r["mujoco"]["constraint_violation_m"])) for r in all_runs.values())
    text = [
        "## 2. Dynamic cases (preset hurel2013, passive)",
        "",
        "Peaks: signed extreme of largest magnitude; differences are taken against our "
        "model's extreme of the same sign. Settling: last exit from +-2 % of the largest "
        "deviation, from the start of the road input; the band column gives it for 2.2 % "
        "and 1.8 % bands (a wide range means a band exit can jump by a period). RMS diff: "
        "RMS of (model - ours) over RMS of ours. All sampled every "
        f"{vc.SAMPLE_DT * 1e3:g} ms. MuJoCo: {vm.TIGHT.describe()}; largest arm-tendon "
        f"stretch over all cases {viol * 1e6:.1f} um.",
        "",
    ]
    for signal, scale in vc.SIGNALS.items():
        unit = "mm" if signal == "body_disp_m" else "m/s^2"
        sel = [
            r | {k: r[k] * scale for k in ("peak", "max", "min")}
            for r in rows
            if r["signal"] == signal
        ]
        text += [f"### {signal} ({unit})", "", markdown(sel, EVENT_COLUMNS), ""]
    text += [
        "### Peak component loads per event (our free-body balance against MuJoCo)",
        "",
        markdown(
            loads,
            [
                ("case", "case", ""),
                ("load", "load", ""),
                ("ours max", "ours_max", ".1f"),
                ("ours min", "ours_min", ".1f"),
                ("MuJoCo max", "mujoco_max", ".1f"),
                ("MuJoCo min", "mujoco_min", ".1f"),
                ("max abs diff", "max_abs_diff", ".2f"),
                ("% of range", "max_abs_diff_pct_of_range", ".3f"),
            ],
        ),
        "",
        "Loads: arm tension +; strut axial compression +; side force along the axis "
        "turned +90 deg (outboard); moment about X on the assembly at N. MuJoCo's arm force "
        "is its tendon-constraint force, its strut loads come from its joint reactions "
        "(`cfrc_int`). Figures: `events.png`, `loads.png`.",
    ]
    return "\n".join(text)


def _inside_results(path: pathlib.Path) -> bool:
    """Whether ``path`` is in ``results/`` (of the working directory or of the repository)."""
    path = path.resolve()
    roots = {(base / "results").resolve() for base in (pathlib.Path.cwd(), REPO)}
    return any(path == root or root in path.parents for root in roots)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__.splitlines()[0],
        epilog=f"The full run writes {OUT}/ (the committed results); --quick writes "
        f"{QUICK_OUT}/ and may not write inside results/.",
    )
    parser.add_argument(
        "--out", type=pathlib.Path, help=f"output directory (default {OUT}; --quick: {QUICK_OUT})"
    )
    parser.add_argument("--quick", action="store_true", help="two cases, fewer bump heights")
    args = parser.parse_args(argv)
    if args.out is None:
        args.out = QUICK_OUT if args.quick else OUT
    elif args.quick and _inside_results(args.out):
        parser.error(f"--out {args.out}: --quick may not write inside results/")
    args.out.mkdir(parents=True, exist_ok=True)
    params = mcpherson.preset("hurel2013")
    cases = vc.CASES[1:2] + vc.CASES[4:] if args.quick else vc.CASES
    sections = [
        "# Validation of the McPherson model (preset hurel2013)",
        kinematics_section(params, args.out),
        dynamics_section(params, args.out, cases),
        settings_section(params, args.out, vc.CASES[3]),
        equivalent_section(params),
        frequency_section(params, args.out),
        linearity_section(params, args.out, quick=args.quick),
    ]
    text = "\n\n".join(sections) + "\n"
    (args.out / "validation.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
