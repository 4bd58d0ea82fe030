"""Parameter study: one model parameter varied, responses overlaid, metrics tabulated.

``python -m benchmarks.sweep --env macpherson_gym/QuarterCar-v0 --param ks
--values 20000,28000,36000 --road step`` runs the passive car of either env once per value
(any field of the env's parameter dataclass, any road: see :func:`benchmarks.runs.parse_road`),
overlays sprung and unsprung acceleration, velocity and displacement (20 s by default, as the
quarter-car source paper did in Simulink), and writes a metric table as CSV and Markdown and the
overlay as PNG to ``results/sweep/``.
"""

from __future__ import annotations

import argparse
import dataclasses
import pathlib
from typing import Any

import gymnasium as gym
import numpy as np

from macpherson_gym import metrics
from macpherson_gym.roads import Bump, Pothole, Step

from .runs import full_env_id, parse_road, run_env
from .tables import markdown, save_csv

__all__ = ["main", "sweep", "metric_row", "sweep_figure"]

PANELS = (
    ("acc", "acceleration [m/s^2]", "body_acc_mps2", "wheel_acc_mps2", 1.0),
    ("vel", "velocity [m/s]", "body_vel_mps", "wheel_vel_mps", 1.0),
    ("disp", "displacement [mm]", "body_disp_m", "wheel_disp_m", 1e3),
)
COLUMNS = [
    ("value", "value", "g"),
    ("body disp. peak [mm]", "disp_peak_mm", "+.2f"),
    ("settling [s]", "disp_settling_s", ".2f"),
    ("body acc. peak [m/s^2]", "acc_peak", "+.3f"),
    ("settling [s]", "acc_settling_s", ".2f"),
    ("acc RMS [m/s^2]", "acc_rms", ".3f"),
    ("Wk acc RMS [m/s^2]", "acc_wk_rms", ".3f"),
    ("tyre-load ratio RMS", "tyre_load_ratio_rms", ".4f"),
    ("tyre-load ratio peak", "tyre_load_ratio_peak", ".3f"),
    ("travel peak [mm]", "travel_peak_mm", ".1f"),
    ("camber RMS [deg]", "camber_rms_deg", ".3f"),
]


def base_params(env_id: str, preset: str | None) -> Any:
    """The env's parameter dataclass (its default preset, or ``preset``)."""
    env = gym.make(full_env_id(env_id), preset=preset)
    params = env.unwrapped.nominal_params
    env.close()
    return params


def sweep(
    env_id: str,
    param: str,
    values: list[float],
    road: Any,
    speed_mps: float,
    duration_s: float,
    preset: str | None = None,
    dt: float = 0.01,
) -> dict[float, dict]:
    """Passive runs with ``param`` set to each value: value -> :func:`runs.run_env` output."""
    base = base_params(env_id, preset)
    names = [f.name for f in dataclasses.fields(base)]
    if param not in names:
        raise ValueError(
            f"param must be a field of {type(base).__name__}: {names!r}, got {param!r}"
        )
    return {
        value: run_env(
            env_id,
            road,
            speed_mps,
            duration_s,
            dt=dt,
            params=dataclasses.replace(base, **{param: value}),
        )
        for value in values
    }


def metric_row(run: dict, road: Any, speed_mps: float) -> dict[str, float]:
    """Event peaks and settling times (for bumps, potholes and steps) and episode metrics."""
    p, dt = run["params"], float(run["dt"])
    row: dict[str, float] = dict(
        metrics.summarize(
            body_acc_mps2=run["body_acc_mps2"],
            dynamic_tyre_load_n=run["dynamic_tyre_load_n"],
            suspension_travel_m=run["suspension_travel_m"],
            actuator_force_n=run["actuator_force_n"],
            dt=dt,
            static_tyre_load_n=p.static_tyre_load_n,
            travel_limit_m=p.travel_limit_m,
            camber_deg=run.get("camber_deg"),
        )
    )
    disp, acc = (np.concatenate([[0.0], run[k]]) for k in ("body_disp_m", "body_acc_mps2"))
    row["disp_peak_mm"] = 1e3 * metrics.peak(disp).value
    row["acc_peak"] = metrics.peak(acc).value
    row["travel_peak_mm"] = 1e3 * row["travel_peak_m"]
    if isinstance(road, (Bump, Pothole, Step)):
        t0 = road.start_m / speed_mps
        final = "tail" if isinstance(road, Step) else None
        row["disp_settling_s"] = metrics.settling_time(disp, dt, t0=t0, final=final)
        row["acc_settling_s"] = metrics.settling_time(acc, dt, t0=t0)
    return row


def sweep_figure(runs: dict[float, dict], title: str, param: str, path: pathlib.Path) -> None:
    """Sprung (left) and unsprung (right) acceleration, velocity and displacement overlaid."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(PANELS), 2, figsize=(12, 8), sharex=True)
    for row, (_, label, sprung, unsprung, scale) in enumerate(PANELS):
        for col, key in enumerate((sprung, unsprung)):
            ax = axes[row][col]
            for value, run in runs.items():
                ax.plot(run["time_s"], scale * run[key], lw=1, label=f"{param} = {value:g}")
            ax.set_ylabel(f"{('sprung', 'unsprung')[col]} {label}")
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> str:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="macpherson_gym/QuarterCar-v0")
    parser.add_argument("--param", required=True, help="a field of the env's parameters")
    parser.add_argument("--values", required=True, help="comma-separated values")
    parser.add_argument("--road", default="step", help="e.g. step, bump:height=0.08, iso:C")
    parser.add_argument("--speed", type=float, default=10.0, help="[m/s]")
    parser.add_argument("--duration", type=float, default=20.0, help="[s]")
    parser.add_argument("--preset", default=None, help="base preset (default: the env's)")
    parser.add_argument("--dt", type=float, default=0.01, help="sample period [s]")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("results/sweep"))
    args = parser.parse_args(argv)
    road = parse_road(args.road)
    values = [float(v) for v in args.values.split(",") if v.strip()]
    runs = sweep(
        args.env, args.param, values, road, args.speed, args.duration, args.preset, args.dt
    )
    rows = [{"value": v} | metric_row(run, road, args.speed) for v, run in runs.items()]
    env_name = full_env_id(args.env).split("/")[-1]
    stem = f"{env_name}_{args.param}_{args.road.replace(':', '_').replace(',', '_')}"
    args.out.mkdir(parents=True, exist_ok=True)
    title = f"{env_name}: {args.param} swept, {args.road} at {args.speed:g} m/s"
    sweep_figure(runs, title, args.param, args.out / f"{stem}.png")
    save_csv(args.out / f"{stem}.csv", rows)
    columns = [c for c in COLUMNS if any(c[1] in r for r in rows)]
    text = f"## {title}\n\n{markdown(rows, columns)}\n\nFigure: `{args.out / stem}.png`\n"
    (args.out / f"{stem}.md").write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
