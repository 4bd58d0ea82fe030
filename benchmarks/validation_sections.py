"""Sections 3-6 of ``python -m benchmarks.validation`` (see :mod:`benchmarks.validation`)."""

from __future__ import annotations

import pathlib

import numpy as np

from macpherson_gym.models import mcpherson, quarter_car

from . import validation_cases as vc
from . import validation_linear as vl
from . import validation_mujoco as vm
from . import validation_plots as plots
from .runs import run_env
from .tables import markdown, save_csv
from .validation_digits import rounded_rows

__all__ = ["settings_section", "equivalent_section", "frequency_section", "linearity_section"]

FREQS_HZ = np.logspace(-1, 1.5, 250)  # [Hz]
RESPONSE_OUTPUTS = ("body_acc_mps2", "suspension_travel_m", "dynamic_tyre_load_n")
LINEARITY_HEIGHTS_M = (0.005, 0.01, 0.02, 0.03, 0.05, 0.08, 0.10, 0.15)
LINEARITY_LIMIT_PCT = 5.0  # [%] RMS error beyond which the linear model "stops being good"


def settings_section(params: mcpherson.McPhersonParams, out: pathlib.Path, case: vc.Case) -> str:
    """What MuJoCo's constraint softness, its time step and our env's control period cost."""
    dt = vc.SAMPLE_DT
    resolution = 2.0 * dt
    ref = vc.run_case(case, params, models=("ours",))["ours"]
    variants = {
        f"MuJoCo {vm.TIGHT.describe()}": (vm.TIGHT, 0.0),
        "MuJoCo, same, timestep 0.25 ms": (vm.SolverSettings(timestep_s=0.00025), 0.0),
        f"MuJoCo defaults: {vm.MUJOCO_DEFAULTS.describe()}": (vm.MUJOCO_DEFAULTS, 0.0),
        "MuJoCo defaults, settled 4 s first": (vm.MUJOCO_DEFAULTS, 4.0),
    }
    runs = {"ours": ref} | {
        name: vm.simulate(
            params, case.road, case.speed_mps, vc.DURATION_S, dt, settings, resolution, settle_s
        )
        for name, (settings, settle_s) in variants.items()
    }
    rows = vc.compare(runs, case, dt)
    for r in rows:
        if r["model"] != "ours":
            run = runs[r["model"]]
            r["violation_um"] = 1e6 * np.max(np.abs(run["constraint_violation_m"]))
            r["arm_diff_n"] = np.max(np.abs(run["arm_force_n"] - ref["arm_force_n"]))
    coarse = run_env(
        "McPherson-v0",
        case.road,
        case.speed_mps,
        vc.DURATION_S,
        params=params,
        actuator={"time_constant_s": 0.0},
    )
    rows += _coarse_rows(ref, coarse, case)
    rows = [r for r in rows if r["model"] != "ours"]
    arm_size = float(np.max(np.abs(ref["arm_force_n"])))  # [N] size of the arm forces compared
    sizes = {"arm_diff_n": arm_size}
    save_csv(out / "solver_settings.csv", rounded_rows(rows, vc.DIFF_KEYS, sizes))
    columns = [
        ("variant", "model", ""),
        ("signal", "signal", ""),
        ("peak diff [%]", "peak_diff_pct", "+.3f"),
        ("settling diff [%]", "settling_diff_pct", "+.3f"),
        ("RMS diff [%]", "rms_diff_pct", ".3f"),
        ("max stretch [um]", "violation_um", ".2f"),
        ("max arm-force diff [N]", "arm_diff_n", ".2f"),
    ]
    rest = vm.MuJoCoCar(params, vm.MUJOCO_DEFAULTS).run(4.0, dt)
    sag_mm, stretch_mm = 1e3 * rest["body_disp_m"][-1], 1e3 * rest["constraint_violation_m"][-1]
    settled = [r for r in rows if r["model"] == "MuJoCo defaults, settled 4 s first"]
    shift = max(abs(r["peak_diff_pct"]) for r in settled)
    text = (
        "MuJoCo's equality constraints are soft: the arm tendon stretches with its load, here "
        "by an amount that grows with the square of the solref time constant. With MuJoCo's "
        f"defaults the arm stretches {stretch_mm:.2f} mm under the static load and the body sits "
        f"{sag_mm:.2f} mm off the design pose, so a run started at the design pose begins with "
        "a transient and its body settles around the sagged pose, not around 0 (settling "
        "'n/a'). Settled first, the stretch still adds compliance to the arm and moves the peaks "
        f"by up to {shift:.1f} %. Tightened (solref twice the time step, solimp 0.9999) the "
        "stretch falls to micrometres and the differences to hundredths of a per cent; halving "
        "the time step (and with it solref) cuts the stretch fourfold and the differences two- to "
        "fourfold, so what is left is MuJoCo's constraint softness, not a difference of the "
        "models. Our env at its default control period reproduces the 2 ms run on the common "
        "instants; its peaks and settling times are those of the 100 Hz samples."
    )
    title = f"## 3. Solver settings and integrators ({case.name}; against our model at 2 ms)"
    return "\n".join([title, "", markdown(rows, columns), "", text])


def _coarse_rows(ref: dict, coarse: dict, case: vc.Case) -> list[dict]:
    """Our env at its default 10 ms control period against the 2 ms run of the same model.

    RMS differences on the common instants; peaks and settling times of the 100 Hz samples
    against those of the 500 Hz samples (what a user of the default env would measure).
    """
    dt, step = vc.SAMPLE_DT, int(round(0.01 / vc.SAMPLE_DT))
    common = {"ours": {k: ref[k][step - 1 :: step] for k in vc.SIGNALS}, "env": coarse}
    rows = [r for r in vc.compare(common, case, 0.01) if r["model"] == "env"]
    for r in rows:
        r |= vc.differences(r, vc.event_metrics(ref[r["signal"]], dt, case.start_s))
        r["model"] = "our env at its defaults (dt 10 ms, 4 RK4 substeps)"
    return rows


def equivalent_section(params: mcpherson.McPhersonParams) -> str:
    """Numbers of the equivalent linear quarter car."""
    qc, d = vl.equivalent_quarter_car(params)
    terms = [{"part": k, "value": v} for k, v in d["wheel_rate_terms_npm"].items()]
    damping = [{"part": k, "value": v} for k, v in d["wheel_damping_terms_nspm"].items()]
    modes = [
        {
            "model": k,
            "f1": m["frequency_hz"][0],
            "z1": m["damping_ratio"][0],
            "f2": m["frequency_hz"][1],
            "z2": m["damping_ratio"][1],
        }
        for k, m in d["modes"].items()
    ]
    part = [("part", "part", ""), ("value", "value", ".1f")]
    return "\n".join(
        [
            "## 4. The equivalent linear quarter car",
            "",
            f"ms = {qc.ms:g} kg, mu = {qc.mu:g} kg, kt = {qc.kt:g} N/m, ct = {qc.ct:g} N s/m "
            f"(unchanged); wheel rate ks = {qc.ks:.1f} N/m; wheel damping cs = {qc.cs:.1f} N s/m; "
            f"actuator motion ratio (strut force per wheel force) {d['motion_ratio']:.4f}.",
            "",
            "Wheel rate [N/m]:",
            "",
            markdown(terms, part),
            "",
            "Wheel damping [N s/m]:",
            "",
            markdown(damping, part),
            "",
            f"Dropped: the inertia of the wheel's lateral motion and rotation with travel, "
            f"m_c = {d['mass_coupling_kg']:.3f} kg, which couples the two masses. Modes:",
            "",
            markdown(
                modes,
                [
                    ("model", "model", ""),
                    ("body [Hz]", "f1", ".4f"),
                    ("zeta", "z1", ".4f"),
                    ("wheel hop [Hz]", "f2", ".4f"),
                    ("zeta", "z2", ".4f"),
                ],
            ),
            "",
            "With m_c restored the modes match the McPherson linearisation to rounding, which "
            "checks the derivation; without it the wheel-hop frequency is about 1.5 % high.",
        ]
    )


def frequency_section(params: mcpherson.McPhersonParams, out: pathlib.Path) -> str:
    """Frequency responses with fixed feedback gains; invariant points with and without ct."""
    qc, _ = vl.equivalent_quarter_car(params)
    inv = vl.invariant_points(params.ms, params.mu, params.kt)
    freqs = np.sort(np.concatenate([FREQS_HZ, [f for f, _ in inv.values()]]))
    responses, rows, wide = {}, [], {"freq_hz": freqs}
    for ct in (0.0, params.ct):
        label = f"tyre damping ct = {ct:g} N s/m"
        models = {
            "McPherson": mcpherson.linearize(params.replace(ct=ct)),
            "quarter car": quarter_car.linearize(qc.replace(ct=ct)),
        }
        responses[label] = {}
        for ctrl, gains in vl.CONTROLLERS.items():
            resp = {
                m: vl.frequency_response(lin, gains, freqs, RESPONSE_OUTPUTS)
                for m, lin in models.items()
            }
            responses[label][ctrl] = resp
            for m, r in resp.items():
                row = {"ct_nspm": ct, "controller": ctrl, "model": m}
                for name, (f0, value) in inv.items():
                    row[f"{name}_ratio"] = float(np.abs(r[name][freqs == f0][0]) / value)
                rows.append(row)
                wide |= {f"{ct:g}|{ctrl}|{m}|{o}": np.abs(r[o]) for o in RESPONSE_OUTPUTS}
    save_csv(out / "invariant_points.csv", rows)
    table = [{k: v[i] for k, v in wide.items()} for i in range(len(freqs))]
    save_csv(out / "frequency_response.csv", table, digits=6)
    plots.frequency_figure(responses, freqs, inv, out / "frequency_response.png")
    (fa, va), (fb, vb) = inv["body_acc_mps2"], inv["suspension_travel_m"]
    return "\n".join(
        [
            "## 5. Frequency responses of the linearised models",
            "",
            f"Invariant points (ct = 0): body acceleration / road = kt/ms = {va:.1f} 1/s^2 at "
            f"sqrt(kt/mu) = {fa:.3f} Hz; travel / road = (ms+mu)/ms = {vb:.4f} at "
            f"sqrt(kt/(ms+mu)) = {fb:.3f} Hz. The table gives each response there over the "
            "invariant value (1 = through the point). They hold for the McPherson linearisation "
            "too: the vertical momentum balance of the car contains no suspension force.",
            "",
            markdown(
                rows,
                [
                    ("ct [N s/m]", "ct_nspm", "g"),
                    ("controller", "controller", ""),
                    ("model", "model", ""),
                    ("acc / (kt/ms) at wheel hop", "body_acc_mps2_ratio", ".4f"),
                    ("travel / ((ms+mu)/ms)", "suspension_travel_m_ratio", ".4f"),
                ],
            ),
            "",
            "With tyre damping the responses there depend on the controller: the points are "
            "gone. Figure: `frequency_response.png` (feedback F = gain x output, along the strut "
            "for McPherson, between the masses for the quarter car); data: "
            "`frequency_response.csv`.",
        ]
    )


def _crossing(heights: list[float], errors: list[float], limit: float) -> float:
    """Height [m] where an error first reaches ``limit`` (log-log interpolation), or NaN."""
    for i in range(1, len(heights)):
        if errors[i] >= limit > errors[i - 1]:
            w = np.log(limit / errors[i - 1]) / np.log(errors[i] / errors[i - 1])
            return float(np.exp(np.log(heights[i - 1]) + w * np.log(heights[i] / heights[i - 1])))
    return float("nan")


def linearity_section(
    params: mcpherson.McPhersonParams, out: pathlib.Path, quick: bool = False
) -> str:
    """Nonlinear against linearised responses for bumps of growing height."""
    heights = LINEARITY_HEIGHTS_M[::2] if quick else LINEARITY_HEIGHTS_M
    rows, limits = [], []
    for speed in (5.0, 10.0):
        sel, hist = vl.linear_vs_nonlinear(params, heights, speed, 1.0)
        rows += sel
        if speed == 10.0:
            histories = {h: hist[h] for h in (0.01, 0.05, 0.10, 0.15) if h in hist}
        lifted = [r["height_m"] for r in sel if r["lift_off"]]
        limit = {"speed_mps": speed, "lift_off_m": min(lifted) if lifted else float("nan")}
        for name in vl.LINEARITY_SIGNALS:
            errs = [r[f"{name}_rms_err_pct"] for r in sel]
            limit[name] = _crossing(list(heights), errs, LINEARITY_LIMIT_PCT)
        limits.append(limit)
    save_csv(out / "linearity.csv", rows)
    plots.linearity_figure(rows, histories, out / "linearity.png")
    err_cols = [(f"{n} err [%]", f"{n}_rms_err_pct", ".2f") for n in vl.LINEARITY_SIGNALS]
    lim_cols = [(f"{n} [m]", n, ".3f") for n in vl.LINEARITY_SIGNALS]
    return "\n".join(
        [
            "## 6. Nonlinear against linearised response (1-cos bumps 1 m long, hurel2013)",
            "",
            markdown(
                rows,
                [
                    ("speed [m/s]", "speed_mps", "g"),
                    ("height [m]", "height_m", "g"),
                    *err_cols,
                    ("tyre lift-off", "lift_off", ""),
                    ("bump stop", "bump_stop", ""),
                ],
            ),
            "",
            f"Bump height at which the RMS error reaches {LINEARITY_LIMIT_PCT:g} % "
            "(log-log interpolation), and the lowest height with tyre lift-off:",
            "",
            markdown(
                limits,
                [
                    ("speed [m/s]", "speed_mps", "g"),
                    *lim_cols,
                    ("first lift-off [m]", "lift_off_m", ".3f"),
                ],
            ),
            "",
            "Below lift-off the error grows in proportion to the height (the quadratic terms of "
            "the geometry; camber is the first output to pass the limit); once the tyre leaves "
            "the road it jumps. Figure: `linearity.png`.",
        ]
    )
