"""Linear views of the McPherson car: its equivalent quarter car, frequency responses, invariants.

**Equivalent quarter car** (``mcpherson-model.md`` section 5). The linearisation
``M q'' + Cd q' + K q = b F + e [z_r, z_r']`` in ``q = (z_s, theta)`` is rewritten in the
quarter car's coordinates ``(z_s, z_u)``, ``z_u = z_s + z_C' theta`` the wheel-centre height. At the
design pose the contact point moves vertically exactly as the wheel centre (``z_T' = z_C'``:
T lies straight below C), so the tyre terms become ``kt z_u`` and everything else in ``K`` and
``Cd`` acts on the travel ``z_u - z_s`` alone: the wheel rate and wheel damping

``k_w = (K_tt - kt z_T'^2) / z_C'^2``, ``c_w = (Cd_tt - ct z_T'^2) / z_C'^2``

(``_tt``: the arm-angle entry) are the quarter car's ``ks`` and ``cs``. They hold the spring
through the motion ratio, the geometric stiffness of the strut preload, of the static tyre load
and of the wheel's weight, and the lateral tyre (see :func:`equivalent_quarter_car` for the
split). The actuator acts through the same motion ratio. The one thing the quarter car cannot
hold is the inertia of the wheel's lateral motion and rotation that goes with travel, ``m_c =
(mu y_C'^2 + Iu phi'^2) / z_C'^2``, which couples the two masses; it is dropped ("same masses"),
and its effect on the modes is reported.

**Invariant points.** Adding the two equations of motion gives the car's vertical momentum
balance ``ms z_s'' + mu z_u'' = kt (z_r - z_u) + ct (z_r' - z_u')``, in which every force between
body and wheel cancels (actuator, spring, damper, and for McPherson the lateral tyre and the mass
coupling). With ``ct = 0``, at ``w = sqrt(kt / mu)`` the body acceleration per road height is
``kt / ms`` and at ``w = sqrt(kt / (ms + mu))`` the travel per road height is ``(ms + mu) / ms``,
whatever the control law. With ``ct > 0`` the road velocity enters too and the points vanish.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import lsim

from macpherson_gym import metrics
from macpherson_gym.models import mcpherson, quarter_car
from macpherson_gym.models.kernel_support import G
from macpherson_gym.models.linear import modes_from_state_matrix
from macpherson_gym.models.mcpherson_linear import second_order_matrices
from macpherson_gym.models.quarter_car import OUTPUT_NAMES, QuarterCarParams
from macpherson_gym.roads import Bump

from .runs import run_env

__all__ = [
    "equivalent_quarter_car",
    "state_feedback",
    "frequency_response",
    "invariant_points",
    "CONTROLLERS",
    "linear_vs_nonlinear",
    "LINEARITY_SIGNALS",
]

#: Fixed feedback laws for the frequency responses: output name -> gain [N per unit output].
CONTROLLERS: dict[str, dict[str, float]] = {
    "passive": {},
    "skyhook 2 kN s/m": {"body_vel_mps": -2000.0},
    "skyhook 5 kN s/m": {"body_vel_mps": -5000.0},
    "groundhook 2 kN s/m": {"wheel_vel_mps": 2000.0},
}


def equivalent_quarter_car(params: mcpherson.McPhersonParams) -> tuple[QuarterCarParams, dict]:
    """The 2-DOF quarter car equivalent to the McPherson linearisation at the design pose.

    Returns
    -------
    QuarterCarParams
        Same masses, tyre and travel limit; ``ks`` = wheel rate, ``cs`` = wheel damping.
    dict
        The derivation's numbers: ``motion_ratio`` (strut per travel, -s'/z_C'),
        ``wheel_rate_terms_npm`` and ``wheel_damping_terms_nspm`` (their parts, [N/m] and
        [N s/m]), ``mass_coupling_kg`` (``m_c``, dropped) and the linear ``modes`` of the
        McPherson car, of the quarter car, and of the quarter car with ``m_c`` restored.
    """
    p = params
    pose = p.design_pose
    c, t = pose.centre, pose.contact
    cdz2 = c.dz**2
    rate_terms = {
        "spring through the motion ratio": p.ks * pose.dstrut**2 / cdz2,
        "strut preload (geometric)": -p.strut_preload_n * pose.ddstrut / cdz2,
        "static tyre load (geometric)": -p.static_tyre_load_n * t.ddz / cdz2,
        "wheel weight (geometric)": p.mu * G * c.ddz / cdz2,
        "lateral tyre": p.kl * t.dy**2 / cdz2,
    }
    damping_terms = {
        "damper through the motion ratio": p.cs * pose.dstrut**2 / cdz2,
        "lateral tyre damping": p.cl * t.dy**2 / cdz2,
    }
    m = second_order_matrices(p)
    wheel_rate = (m["stiffness"][1, 1] - p.kt * t.dz**2) / cdz2
    wheel_damping = (m["damping"][1, 1] - p.ct * t.dz**2) / cdz2
    qc = QuarterCarParams(
        ms=p.ms,
        mu=p.mu,
        ks=float(wheel_rate),
        cs=float(wheel_damping),
        kt=p.kt,
        ct=p.ct,
        travel_limit_m=p.travel_limit_m,
        bump_stop_stiffness=p.bump_stop_stiffness,
    )
    coupling = float((p.mu * c.dy**2 + p.Iu * pose.dphi**2) / cdz2)
    mass = np.array([[p.ms + coupling, -coupling], [-coupling, p.mu + coupling]])
    stiff = np.array([[qc.ks, -qc.ks], [-qc.ks, qc.ks + qc.kt]])
    damp = np.array([[qc.cs, -qc.cs], [-qc.cs, qc.cs + qc.ct]])
    inv = np.linalg.inv(mass)
    a_coupled = np.block([[np.zeros((2, 2)), np.eye(2)], [-inv @ stiff, -inv @ damp]])
    modes = {
        "McPherson (linearised)": mcpherson.linear_modes(p),
        "equivalent quarter car": quarter_car.linear_modes(qc),
        "quarter car with m_c": modes_from_state_matrix(a_coupled),
    }
    details = {
        "motion_ratio": float(-pose.dstrut / c.dz),
        "wheel_rate_terms_npm": {k: float(v) for k, v in rate_terms.items()},
        "wheel_damping_terms_nspm": {k: float(v) for k, v in damping_terms.items()},
        "mass_coupling_kg": coupling,
        "modes": modes,
    }
    return qc, details


def state_feedback(c: np.ndarray, gains: dict[str, float]) -> np.ndarray:
    """Gain row ``k`` of ``F = k x`` [N per state unit] from gains on named outputs.

    ``c`` is the output matrix of ``linearize`` (rows :data:`OUTPUT_NAMES`); only outputs
    without feedthrough (positions and velocities) may be fed back.
    """
    k = np.zeros(c.shape[1])
    for name, gain in gains.items():
        k = k + gain * c[OUTPUT_NAMES.index(name)]
    return k


def frequency_response(
    linear, gains: dict[str, float], freqs_hz: np.ndarray, outputs: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """Complex response per metre of road height, with ``F = k x`` from :func:`state_feedback`.

    Parameters
    ----------
    linear : tuple
        ``(A, B, E, C, D)`` of a model's ``linearize``.
    gains : dict
        Output name -> feedback gain (see :data:`CONTROLLERS`).
    freqs_hz : ndarray, shape (n,)
    outputs : tuple of str
        Names from :data:`OUTPUT_NAMES`.

    Returns
    -------
    dict
        Output name -> complex ndarray, shape (n,) [output unit per m].
    """
    a, b, e, c, d = linear
    k = state_feedback(c, gains)
    a_cl = a + b @ k[None, :]
    c_cl = c + d[:, :1] @ k[None, :]
    out = {name: np.zeros(len(freqs_hz), complex) for name in outputs}
    rows = [OUTPUT_NAMES.index(name) for name in outputs]
    eye = np.eye(a.shape[0])
    for i, f in enumerate(np.asarray(freqs_hz, dtype=float)):
        s = 2j * np.pi * f
        road = e[:, 0] + s * e[:, 1]  # z_r and its rate s z_r
        x = np.linalg.solve(s * eye - a_cl, road)
        y = c_cl[rows] @ x + d[rows, 1] + s * d[rows, 2]
        for name, value in zip(outputs, y, strict=True):
            out[name][i] = value
    return out


def invariant_points(ms: float, mu: float, kt: float) -> dict[str, tuple[float, float]]:
    """The two invariant points: name -> (frequency [Hz], magnitude per m of road)."""
    return {
        "body_acc_mps2": (np.sqrt(kt / mu) / (2 * np.pi), kt / ms),
        "suspension_travel_m": (np.sqrt(kt / (ms + mu)) / (2 * np.pi), (ms + mu) / ms),
    }


#: Signals compared between the nonlinear and the linearised McPherson car.
LINEARITY_SIGNALS = ("body_acc_mps2", "suspension_travel_m", "dynamic_tyre_load_n", "camber_deg")


def linear_response(
    params: mcpherson.McPhersonParams,
    road,
    speed_mps: float,
    time_s: np.ndarray,
    resolution_s: float,
    oversample: int = 4,
) -> dict[str, np.ndarray]:
    """Passive response of the linearised car (``lsim``, first-order hold) at ``time_s`` [s].

    The road is realised on a grid ``oversample`` times finer than ``time_s`` (uniform, from
    ``dt``), as the env realises it, and both its height and rate drive the model.
    """
    a, _, e, c, d = mcpherson.linearize(params)
    dt = float(time_s[1] - time_s[0])
    t = np.arange(0, oversample * len(time_s) + 1) * (dt / oversample)
    z, slope = road.realize(speed_mps * t, speed_mps, np.random.default_rng(0), resolution_s)
    u = np.column_stack([z - z[0], speed_mps * slope])
    _, y, _ = lsim((a, e, c, d[:, 1:]), u, t)
    y = y[oversample::oversample]
    return {name: y[:, i] for i, name in enumerate(OUTPUT_NAMES)}


def linear_vs_nonlinear(
    params: mcpherson.McPhersonParams,
    heights_m: tuple[float, ...],
    speed_mps: float,
    length_m: float,
    duration_s: float = 4.0,
    dt: float = 0.005,
) -> tuple[list[dict], dict]:
    """Bumps of growing height: nonlinear env against the linearisation.

    Returns
    -------
    rows : list of dict
        Per height: ``<signal>_rms_err_pct`` (RMS of the difference over the RMS of the
        nonlinear response, %) and ``<signal>_peak_ratio`` (nonlinear / linear largest
        magnitude) for :data:`LINEARITY_SIGNALS`, ``lift_off`` (the tyre left the road) and
        ``bump_stop`` (travel past the limit).
    histories : dict
        height -> {"nonlinear": run, "linear": outputs}, for the figures.
    """
    rows, histories = [], {}
    for height in heights_m:
        road = Bump(height, length_m)
        run = run_env(
            "McPherson-v0",
            road,
            speed_mps,
            duration_s,
            dt=dt,
            substeps=2,
            params=params,
            actuator={"time_constant_s": 0.0},
        )
        lin = linear_response(params, road, speed_mps, np.concatenate([[0.0], run["time_s"]]), dt)
        lin = {k: v[: len(run["time_s"])] for k, v in lin.items()}
        row = {"height_m": height, "speed_mps": speed_mps, "length_m": length_m}
        for name in LINEARITY_SIGNALS:
            diff = run[name] - lin[name]
            row[f"{name}_rms_err_pct"] = 100.0 * metrics.rms(diff) / metrics.rms(run[name])
            row[f"{name}_peak_ratio"] = np.max(np.abs(run[name])) / np.max(np.abs(lin[name]))
        row["lift_off"] = bool(np.min(run["tyre_force_n"]) <= 0.0)
        row["bump_stop"] = bool(np.max(np.abs(run["suspension_travel_m"])) > params.travel_limit_m)
        rows.append(row)
        histories[height] = {"nonlinear": run, "linear": lin}
    return rows, histories
