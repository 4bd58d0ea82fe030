"""Figures of ``python -m benchmarks.validation`` (matplotlib, Agg, written as PNG)."""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from macpherson_gym.models.mcpherson_loads import LOAD_NAMES  # noqa: E402

from .validation_cases import SIGNALS  # noqa: E402
from .validation_linear import LINEARITY_SIGNALS  # noqa: E402

STYLE = {
    "ours": ("C0", "-", "our model"),
    "mujoco": ("C3", "--", "MuJoCo"),
    "quarter_car": ("C2", ":", "equivalent quarter car"),
}
LABELS = {
    "body_disp_m": "body displacement [mm]",
    "body_acc_mps2": "body acceleration [m/s^2]",
    "suspension_travel_m": "travel [mm]",
    "dynamic_tyre_load_n": "dynamic tyre load [N]",
    "camber_deg": "camber [deg]",
    "arm_force_n": "arm force [N] (tension +)",
    "strut_force_n": "strut axial force [N] (compr. +)",
    "strut_side_force_n": "strut side force [N]",
    "strut_moment_nm": "moment at N [N m]",
}
SCALE = {"body_disp_m": 1e3, "suspension_travel_m": 1e3}


def _save(fig: plt.Figure, path: pathlib.Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def kinematics_figure(ours: dict, mj: dict, path: pathlib.Path) -> None:
    """Camber, track change and strut length against travel; MuJoCo as markers; differences."""
    keys = (
        ("camber_deg", "camber [deg]", 1.0),
        ("track_change_m", "track change [mm]", 1e3),
        ("strut_length_change_m", "strut length change [mm]", 1e3),
    )
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.5), sharex=True)
    travel = 1e3 * mj["suspension_travel_m"]
    for col, (key, label, scale) in enumerate(keys):
        ax = axes[0][col]
        ax.plot(travel, scale * ours[key], "C0-", label="our model (closed form)")
        ax.plot(travel, scale * mj[key], "C3o", ms=3.5, mfc="none", label="MuJoCo")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        diff = axes[1][col]
        diff.plot(travel, scale * (mj[key] - ours[key]), "k.-", lw=0.8)
        diff.set_ylabel(f"MuJoCo - ours [{label.split('[')[1]}")
        diff.set_xlabel("wheel travel [mm] (jounce +)")
        diff.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.suptitle("Kinematics, chassis fixed (preset hurel2013)")
    _save(fig, path)


def events_figure(all_runs: dict, cases, path: pathlib.Path) -> None:
    """Body displacement and acceleration of every case, three models overlaid."""
    fig, axes = plt.subplots(
        len(SIGNALS), len(cases), figsize=(3.6 * len(cases), 6.0), squeeze=False, sharex="col"
    )
    for col, case in enumerate(cases):
        for row, signal in enumerate(SIGNALS):
            ax = axes[row][col]
            for model, run in all_runs[case.name].items():
                color, ls, label = STYLE[model]
                t = np.arange(1, len(run[signal]) + 1) * (run["time_s"][1] - run["time_s"][0])
                ax.plot(
                    t, SCALE.get(signal, 1.0) * run[signal], color=color, ls=ls, lw=1.1, label=label
                )
            ax.set_xlim(0, 3.5)
            ax.grid(alpha=0.3)
            if col == 0:
                ax.set_ylabel(LABELS[signal])
        axes[0][col].set_title(case.name, fontsize=9)
        axes[-1][col].set_xlabel("time [s]")
    axes[0][0].legend(fontsize=7)
    _save(fig, path)


def loads_figure(runs: dict, case_name: str, path: pathlib.Path) -> None:
    """The four component loads over one case: our free-body balance against MuJoCo."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    for ax, name in zip(axes.flat, LOAD_NAMES, strict=True):
        for model in ("ours", "mujoco"):
            color, ls, label = STYLE[model]
            ax.plot(runs[model]["time_s"], runs[model][name], color=color, ls=ls, label=label)
        ax.set_ylabel(LABELS[name])
        ax.set_xlim(0, 2.5)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"Component loads on the wheel assembly: {case_name}")
    _save(fig, path)


def frequency_figure(
    responses: dict, freqs: np.ndarray, invariants: dict, path: pathlib.Path
) -> None:
    """|road -> output| for each tyre damping (columns), controller (colour), model (line)."""
    outputs = ("body_acc_mps2", "suspension_travel_m", "dynamic_tyre_load_n")
    units = {
        "body_acc_mps2": "[1/s^2]",
        "suspension_travel_m": "[-]",
        "dynamic_tyre_load_n": "[N/m]",
    }
    columns = list(responses)
    fig, axes = plt.subplots(
        len(outputs), len(columns), figsize=(6.2 * len(columns), 10), squeeze=False, sharex=True
    )
    for col, ct_label in enumerate(columns):
        for row, out in enumerate(outputs):
            ax = axes[row][col]
            for i, (ctrl, models) in enumerate(responses[ct_label].items()):
                for model, ls in (("McPherson", "-"), ("quarter car", "--")):
                    label = f"{ctrl}, {model}" if row == 0 else None
                    ax.loglog(
                        freqs, np.abs(models[model][out]), color=f"C{i}", ls=ls, lw=1.1, label=label
                    )
            if out in invariants:
                f0, value = invariants[out]
                ax.axvline(f0, color="0.5", lw=0.8, ls=":")
                ax.plot([f0], [value], "ko", mfc="none", ms=9, label=None)
            ax.set_ylabel(f"|{LABELS[out].split(' [')[0]} / road height| {units[out]}")
            ax.grid(alpha=0.3, which="both")
        axes[0][col].set_title(ct_label)
        axes[-1][col].set_xlabel("frequency [Hz]")
    axes[0][0].legend(fontsize=7, ncol=2)
    fig.suptitle(
        "Linearised McPherson (solid) and equivalent quarter car (dashed); circles: "
        "invariant points"
    )
    _save(fig, path)


def linearity_figure(rows: list[dict], histories: dict, path: pathlib.Path) -> None:
    """Error of the linearisation against bump height, and responses per unit height."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for speed, marker in ((5.0, "o"), (10.0, "s")):
        sel = [r for r in rows if r["speed_mps"] == speed]
        h = [100 * r["height_m"] for r in sel]
        for i, name in enumerate(LINEARITY_SIGNALS):
            axes[0].loglog(
                h,
                [r[f"{name}_rms_err_pct"] for r in sel],
                f"C{i}{marker}-",
                label=f"{name} @ {speed:g} m/s",
                lw=1,
            )
        lifted = [100 * r["height_m"] for r in sel if r["lift_off"]]
        if lifted:
            axes[0].axvline(min(lifted), color="k", ls=":" if speed == 5 else "--", lw=0.8)
    axes[0].axhline(5.0, color="r", lw=0.8)
    axes[0].set_xlabel("bump height [cm] (1-cos, 1 m long)")
    axes[0].set_ylabel("RMS(nonlinear - linear) / RMS(nonlinear) [%]")
    axes[0].set_title("linearisation error (red: 5 %; black: first tyre lift-off)", fontsize=9)
    axes[0].legend(fontsize=6)
    axes[0].grid(alpha=0.3, which="both")
    for ax, name in zip(axes[1:], ("body_acc_mps2", "camber_deg"), strict=True):
        for i, (height, hist) in enumerate(sorted(histories.items())):
            t = hist["nonlinear"]["time_s"]
            ax.plot(
                t,
                hist["nonlinear"][name] / height,
                color=f"C{i}",
                lw=1,
                label=f"{100 * height:g} cm",
            )
        t = hist["nonlinear"]["time_s"]
        ax.plot(t, hist["linear"][name] / height, "k--", lw=1.2, label="linear (any height)")
        ax.set_xlim(0, 1.5)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{LABELS[name]} per m of bump height")
        ax.set_title("nonlinear response / height, 10 m/s", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    _save(fig, path)
