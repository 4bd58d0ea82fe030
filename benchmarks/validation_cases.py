"""The paper's dynamic cases: our McPherson model, MuJoCo and the equivalent quarter car.

Cases (``mcpherson-model.md`` section 5, preset ``hurel2013``, passive car): 1-cos bump 0.05 m x
1.0 m at 5 and 10 m/s, the same as a pothole, and a 0.10 m x 2.0 m bump at 5 m/s; each starts
1 m into the road. All three models are sampled at the same instants (:data:`SAMPLE_DT`). Peak
and 2 % settling time follow section 4 (:mod:`macpherson_gym.metrics`). Settling times jump when
the last exit from the band moves to an earlier or later oscillation, so each is also computed
with the band at 1.8 % and 2.2 % (:data:`BAND_SPREAD`): where those differ by a large fraction
of a period, small model differences can move the settling time by as much.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from macpherson_gym import metrics
from macpherson_gym.models import mcpherson
from macpherson_gym.models.mcpherson_loads import LOAD_NAMES, component_loads
from macpherson_gym.roads import Bump, Pothole

from . import validation_mujoco as vm
from .runs import road_rate, run_env
from .validation_linear import equivalent_quarter_car

__all__ = [
    "Case",
    "CASES",
    "SAMPLE_DT",
    "SIGNALS",
    "run_case",
    "event_metrics",
    "differences",
    "compare",
    "DIFF_KEYS",
    "load_rows",
]

SAMPLE_DT = 0.002  # [s] sample (control) period of every model in the comparison
DURATION_S = 6.0  # [s] long enough for every case to settle
BAND = 0.02  # [-] settling band, fraction of the largest deviation
BAND_SPREAD = (0.018, 0.022)  # [-] bands that show how sensitive a settling time is
SIGNALS = {"body_disp_m": 1e3, "body_acc_mps2": 1.0}  # signal -> display scale (mm, m/s^2)
MODELS = ("ours", "mujoco", "quarter_car")
DIFF_KEYS = ("peak_diff_pct", "settling_diff_pct", "rms_diff_pct")  # compare()'s [%] of ours


@dataclass(frozen=True)
class Case:
    """One road event at one speed."""

    name: str
    road: Any  # a macpherson_gym.roads event
    speed_mps: float  # [m/s]

    @property
    def start_s(self) -> float:
        """Time the road input starts [s]."""
        return self.road.start_m / self.speed_mps


CASES = (
    Case("bump 0.05 x 1.0 m @ 5 m/s", Bump(0.05, 1.0), 5.0),
    Case("bump 0.05 x 1.0 m @ 10 m/s", Bump(0.05, 1.0), 10.0),
    Case("pothole 0.05 x 1.0 m @ 5 m/s", Pothole(0.05, 1.0), 5.0),
    Case("pothole 0.05 x 1.0 m @ 10 m/s", Pothole(0.05, 1.0), 10.0),
    Case("bump 0.10 x 2.0 m @ 5 m/s", Bump(0.10, 2.0), 5.0),
)


def _ours_loads(run: dict, case: Case, resolution_s: float) -> dict[str, np.ndarray]:
    """Component loads of our model along its run, from the stored states."""
    road_zd = road_rate(case.road, case.speed_mps, run["time_s"], resolution_s)
    q = run["state"][:, :-1]
    return component_loads(q, run["actuator_force_n"], run["road_height_m"], road_zd, run["params"])


def run_case(
    case: Case,
    params: mcpherson.McPhersonParams,
    duration_s: float = DURATION_S,
    settings: vm.SolverSettings = vm.TIGHT,
    sample_dt: float = SAMPLE_DT,
    models: tuple[str, ...] = MODELS,
) -> dict[str, dict[str, np.ndarray]]:
    """Time histories of one case: model name -> signals (arrays over the same samples).

    ``ours`` and ``quarter_car`` are the envs (RK4, one step per sample; loads of ``ours``
    from its states); ``mujoco`` is :func:`validation_mujoco.simulate` with ``settings``.
    """
    resolution = 2.0 * sample_dt  # the envs' event resolution at one substep per sample
    common = {"dt": sample_dt, "substeps": 1, "actuator": {"time_constant_s": 0.0}}
    out: dict[str, dict[str, np.ndarray]] = {}
    if "ours" in models:
        run = run_env(
            "McPherson-v0", case.road, case.speed_mps, duration_s, params=params, **common
        )
        out["ours"] = run | _ours_loads(run, case, resolution)
    if "mujoco" in models:
        out["mujoco"] = vm.simulate(
            params, case.road, case.speed_mps, duration_s, sample_dt, settings, resolution
        )
    if "quarter_car" in models:
        qc, _ = equivalent_quarter_car(params)
        out["quarter_car"] = run_env(
            "QuarterCar-v0", case.road, case.speed_mps, duration_s, params=qc, **common
        )
    return out


def event_metrics(signal: np.ndarray, dt: float, t0: float) -> dict[str, float]:
    """Peak (signed, max, min) and settling time (2 %, and at the spread bands) of a record.

    Records are sampled at ``dt, 2 dt, ...``; a zero sample for the rest state at time 0 is
    prepended so that :func:`metrics.settling_time` measures from the start of the input.
    """
    x = np.concatenate([[0.0], signal])
    pk = metrics.peak(x)
    row = {"peak": pk.value, "max": pk.maximum, "min": pk.minimum, "t_peak_s": pk.index * dt}
    row["settling_s"] = metrics.settling_time(x, dt, t0=t0, band=BAND)
    for band in BAND_SPREAD:
        row[f"settling_{band * 100:g}pct_s"] = metrics.settling_time(x, dt, t0=t0, band=band)
    return row


def differences(row: dict[str, float], base: dict[str, float]) -> dict[str, float]:
    """Peak and settling-time differences [%] of :func:`event_metrics` rows from ``base``.

    The peak is compared with the row's extreme of the sign of the base's peak, so that a
    response whose largest swing changes sign is not reported as 200 % off.
    """
    same_sign = row["max"] if base["peak"] > 0 else row["min"]
    return {
        "peak_diff_pct": 100.0 * (same_sign / base["peak"] - 1.0),
        "settling_diff_pct": 100.0 * (row["settling_s"] / base["settling_s"] - 1.0),
    }


def compare(
    runs: dict[str, dict[str, np.ndarray]], case: Case, dt: float = SAMPLE_DT
) -> list[dict[str, Any]]:
    """Rows of the paper's table 3 for one case, with the differences from our model.

    One row per (signal, model): the :func:`event_metrics`, the peak difference from ``ours``
    [%] (of the model's extreme with the sign of our peak), the settling-time difference [%],
    and the RMS difference of the time histories over the RMS of ours [%].
    """
    rows = []
    ref = runs["ours"]
    for signal in SIGNALS:
        base = event_metrics(ref[signal], dt, case.start_s)
        for model, run in runs.items():
            row = {"case": case.name, "signal": signal, "model": model}
            row |= event_metrics(run[signal], dt, case.start_s)
            row |= differences(row, base)
            diff = run[signal] - ref[signal]
            row["rms_diff_pct"] = 100.0 * metrics.rms(diff) / metrics.rms(ref[signal])
            rows.append(row)
    return rows


def load_rows(runs: dict[str, dict[str, np.ndarray]], case: Case) -> list[dict[str, Any]]:
    """Peak loads per event (max and min of each load) of our model and of MuJoCo."""
    rows = []
    for name in LOAD_NAMES:
        ours, other = runs["ours"][name], runs["mujoco"][name]
        span = float(np.ptp(ours))
        rows.append(
            {
                "case": case.name,
                "load": name,
                "ours_max": float(ours.max()),
                "ours_min": float(ours.min()),
                "mujoco_max": float(other.max()),
                "mujoco_min": float(other.min()),
                "max_abs_diff": float(np.max(np.abs(ours - other))),
                "max_abs_diff_pct_of_range": 100.0 * float(np.max(np.abs(ours - other))) / span,
            }
        )
    return rows
