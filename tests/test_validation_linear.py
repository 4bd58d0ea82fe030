"""Equivalent quarter car, frequency responses, invariant points (validation_linear)."""

import control
import numpy as np
import pytest

from benchmarks import validation_linear as vl
from macpherson_gym.models import mcpherson, quarter_car
from macpherson_gym.models.quarter_car import OUTPUT_NAMES

HUREL = mcpherson.preset("hurel2013")
GAINS = [
    {},
    {"body_vel_mps": -3000.0},
    {"wheel_vel_mps": 1500.0},
    {"suspension_travel_m": 8000.0, "travel_rate_mps": -700.0, "body_disp_m": -4000.0},
]


def _invariant_points(ms, mu, kt):
    """Hedrick & Butsuen's invariant points, written here from the equations of motion.

    Any force ``F`` between the masses cancels in the sum ``ms a_s + mu a_u = -kt (z_u - z_r)``.
    At ``w^2 = kt / mu`` the wheel's ``mu a_u = -kt z_u``, so ``ms a_s = kt z_r``: body
    acceleration ``kt / ms`` per metre of road. At ``w^2 = kt / (ms + mu)`` the sum reads
    ``ms (z_s - z_u) = -(ms + mu) z_r``: travel ``(ms + mu) / ms`` per metre."""
    return {
        "body_acc_mps2": (np.sqrt(kt / mu) / (2 * np.pi), kt / ms),
        "suspension_travel_m": (np.sqrt(kt / (ms + mu)) / (2 * np.pi), (ms + mu) / ms),
    }


def test_invariant_points_in_numbers():
    # preset "swift" (ms 422 kg, mu 87.5 kg, kt 190 kN/m): wheel hop at 7.416 Hz, 450.2 /s^2
    inv, mine = vl.invariant_points(422.0, 87.5, 190e3), _invariant_points(422.0, 87.5, 190e3)
    for name in mine:  # a square root and two quotients: 4 eps
        assert inv[name] == pytest.approx(mine[name], rel=4 * np.finfo(float).eps)
    # to the digits written (5e-6 relative)
    assert mine["body_acc_mps2"] == pytest.approx((7.41640, 450.237), rel=5e-6)
    assert mine["suspension_travel_m"] == pytest.approx((3.07344, 1.20735), rel=5e-6)


@pytest.mark.parametrize("qc", [quarter_car.preset("swift"), quarter_car.preset("benchmark")])
def test_invariant_points_of_the_linear_quarter_car_without_tyre_damping(qc):
    inv = _invariant_points(qc.ms, qc.mu, qc.kt)
    for gains in GAINS:
        for name, (f0, value) in inv.items():
            r = vl.frequency_response(quarter_car.linearize(qc), gains, np.array([f0]), (name,))
            assert abs(r[name][0]) == pytest.approx(value, rel=1e-9), (gains, name)


def test_tyre_damping_removes_the_invariant_points():
    qc = quarter_car.preset("swift").replace(ct=2500.0)
    f0, value = _invariant_points(qc.ms, qc.mu, qc.kt)["body_acc_mps2"]
    lin = quarter_car.linearize(qc)
    ratios = [
        abs(vl.frequency_response(lin, g, np.array([f0]), ("body_acc_mps2",))["body_acc_mps2"][0])
        / value
        for g in GAINS
    ]
    assert max(ratios) - min(ratios) > 0.1


def test_invariant_points_hold_for_the_linearised_mcpherson_car():
    p = HUREL.replace(ct=0.0)
    for gains in GAINS:
        for name, (f0, value) in _invariant_points(p.ms, p.mu, p.kt).items():
            r = vl.frequency_response(mcpherson.linearize(p), gains, np.array([f0]), (name,))
            assert abs(r[name][0]) == pytest.approx(value, rel=1e-9)


def test_frequency_response_matches_python_control():
    a, b, e, c, d = quarter_car.linearize(quarter_car.preset("swift").replace(ct=300.0))
    freqs = np.array([0.3, 1.2, 7.5, 20.0])
    ours = vl.frequency_response((a, b, e, c, d), {}, freqs, OUTPUT_NAMES)
    sys = control.ss(a, e, c, d[:, 1:])  # inputs: road height and road rate
    w = 2 * np.pi * freqs
    resp = control.frequency_response(sys, w)
    value = resp.magnitude * np.exp(1j * resp.phase)  # (outputs, inputs, freqs)
    expected = value[:, 0, :] + 1j * w * value[:, 1, :]
    for i, name in enumerate(OUTPUT_NAMES):
        np.testing.assert_allclose(ours[name], expected[i], rtol=1e-9, atol=1e-12)


def test_equivalent_quarter_car_keeps_masses_and_sums_its_parts():
    qc, d = vl.equivalent_quarter_car(HUREL)
    assert (qc.ms, qc.mu, qc.kt, qc.ct) == (HUREL.ms, HUREL.mu, HUREL.kt, HUREL.ct)
    assert qc.ks == pytest.approx(sum(d["wheel_rate_terms_npm"].values()), rel=1e-12)
    assert qc.cs == pytest.approx(sum(d["wheel_damping_terms_nspm"].values()), rel=1e-12)
    spring = d["wheel_rate_terms_npm"]["spring through the motion ratio"]
    assert spring == pytest.approx(HUREL.ks * d["motion_ratio"] ** 2, rel=1e-12)


def test_restoring_the_mass_coupling_recovers_the_mcpherson_modes():
    _, d = vl.equivalent_quarter_car(HUREL)
    exact, coupled = d["modes"]["McPherson (linearised)"], d["modes"]["quarter car with m_c"]
    for key in ("frequency_hz", "damping_ratio"):
        np.testing.assert_allclose(coupled[key], exact[key], rtol=1e-9)
    plain = d["modes"]["equivalent quarter car"]["frequency_hz"]
    np.testing.assert_allclose(plain, exact["frequency_hz"], rtol=0.03)


def test_small_bump_nonlinear_response_matches_the_linearisation():
    rows, _ = vl.linear_vs_nonlinear(HUREL, (0.002,), 10.0, 1.0, duration_s=1.5)
    for name in vl.LINEARITY_SIGNALS:
        assert rows[0][f"{name}_rms_err_pct"] < 0.5, name
    assert not rows[0]["lift_off"]
