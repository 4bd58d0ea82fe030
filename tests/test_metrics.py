"""Tests of `macpherson_gym.metrics` (and the Wk weighting it re-exports) against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from macpherson_gym import metrics

ISO_TABLE = [(1.0, 0.48), (4.0, 0.97), (6.3, 1.05), (12.5, 0.90)]  # standards.md [Hz], [-]


def _sine(f_hz: float, dt: float, duration_s: float, amplitude: float = 1.0):
    t = np.arange(round(duration_s / dt)) * dt
    return t, amplitude * np.sin(2 * np.pi * f_hz * t)


# --- Wk weighting -------------------------------------------------------------------------------


@pytest.mark.parametrize(("f_hz", "reference"), ISO_TABLE)
def test_wk_analogue_matches_iso_table(f_hz, reference):
    assert abs(metrics.wk_analogue(f_hz)) == pytest.approx(reference, rel=0.02)


def test_wk_analogue_dc_zero_and_conjugate_symmetric():
    f = np.array([0.3, 2.0, 40.0])
    assert metrics.wk_analogue(0.0) == 0
    np.testing.assert_allclose(metrics.wk_analogue(-f), np.conj(metrics.wk_analogue(f)))
    assert metrics.wk_analogue(f).shape == (3,)


@pytest.mark.parametrize("dt", [0.01, 0.001])
@pytest.mark.parametrize("f_hz", [f for f, _ in ISO_TABLE])
def test_wk_weight_sinusoid_gain_matches_analogue(dt, f_hz):
    _, x = _sine(f_hz, dt, 20.0)
    y = metrics.wk_weight(x, dt)
    settled = slice(round(5.0 / dt), None)  # the start-up transient has decayed (exp(-1.78 t))
    gain = metrics.rms(y[settled]) / metrics.rms(x[settled])
    assert gain == pytest.approx(abs(metrics.wk_analogue(f_hz)), rel=0.02)


@pytest.mark.parametrize("f_hz", [1.0, 12.5])
def test_wk_weight_keeps_the_analogue_phase(f_hz):
    dt = 0.01
    t, x = _sine(f_hz, dt, 20.0)
    y = metrics.wk_weight(x, dt)
    h = metrics.wk_analogue(f_hz)
    expected = abs(h) * np.sin(2 * np.pi * f_hz * t + np.angle(h))
    inner = slice(1000, -100)  # past the start-up transient, before the end's small pre-echo
    np.testing.assert_allclose(y[inner], expected[inner], atol=1e-3)


def test_wk_weight_does_not_wrap_the_end_onto_the_start():
    x = np.zeros(2000)
    x[-10] = 1.0  # an impulse near the end: a circular convolution would ring at the start
    y = metrics.wk_weight(x, 0.01, remove_mean=False)
    assert np.max(np.abs(y[:1000])) < 1e-3 * np.max(np.abs(y))


def test_wk_weight_removes_a_constant_offset_without_transient():
    _, x = _sine(4.0, 0.01, 10.0)
    np.testing.assert_allclose(
        metrics.wk_weight(x + 9.81, 0.01), metrics.wk_weight(x, 0.01), atol=1e-9
    )


def test_wk_weight_batch_equals_rows():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((2, 3, 500))
    y = metrics.wk_weight(x, 0.01)
    assert y.shape == x.shape
    np.testing.assert_allclose(y[1, 2], metrics.wk_weight(x[1, 2], 0.01), atol=1e-12)


@settings(max_examples=20, deadline=None)
@given(a=st.floats(-10, 10), b=st.floats(-10, 10), seed=st.integers(0, 2**16))
def test_wk_weight_is_linear(a, b, seed):
    rng = np.random.default_rng(seed)
    x, z = rng.standard_normal((2, 300))
    lhs = metrics.wk_weight(a * x + b * z, 0.01)
    rhs = a * metrics.wk_weight(x, 0.01) + b * metrics.wk_weight(z, 0.01)
    np.testing.assert_allclose(lhs, rhs, atol=1e-9)


# --- RMS, VDV, crest factor ---------------------------------------------------------------------


def test_rms_of_sine_is_amplitude_over_root_two():
    _, x = _sine(2.0, 0.01, 10.0, amplitude=3.0)
    assert metrics.rms(x) == pytest.approx(3.0 / math.sqrt(2), rel=1e-12)
    batch = metrics.rms(np.stack([x, 2 * x]))
    np.testing.assert_allclose(batch, [3.0 / math.sqrt(2), 6.0 / math.sqrt(2)], rtol=1e-12)


def test_weighted_rms_of_sine():
    f_hz, amplitude = 4.0, 2.0
    _, x = _sine(f_hz, 0.01, 60.0, amplitude)
    expected = abs(metrics.wk_analogue(f_hz)) * amplitude / math.sqrt(2)
    assert metrics.weighted_rms_acceleration(x, 0.01) == pytest.approx(expected, rel=0.01)


def test_vdv_unweighted_sine_closed_form():
    amplitude, duration = 1.5, 10.0
    _, x = _sine(2.0, 0.01, duration, amplitude)
    expected = (3 / 8) ** 0.25 * amplitude * duration**0.25
    assert metrics.vdv(x, 0.01, weighted=False) == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("f_hz", [1.0, 6.3])
def test_vdv_weighted_sine_closed_form(f_hz):
    amplitude, duration = 2.0, 60.0
    _, x = _sine(f_hz, 0.01, duration, amplitude)
    a_peak = abs(metrics.wk_analogue(f_hz)) * amplitude
    expected = (3 / 8) ** 0.25 * a_peak * duration**0.25
    assert metrics.vdv(x, 0.01) == pytest.approx(expected, rel=0.01)


def test_crest_factor_of_sine_and_zero_record():
    _, x = _sine(2.5, 0.01, 10.0)  # 40 samples a period: the crest is sampled
    assert metrics.crest_factor(x) == pytest.approx(math.sqrt(2), rel=1e-9)
    assert math.isnan(metrics.crest_factor(np.zeros(10)))


# --- road holding, working space, effort --------------------------------------------------------


def test_dynamic_tyre_load_ratio_closed_form():
    _, load = _sine(3.0, 0.01, 10.0, amplitude=900.0)
    assert metrics.dynamic_tyre_load_ratio(load, 3000.0) == pytest.approx(
        900.0 / math.sqrt(2) / 3000.0, rel=1e-12
    )
    ratios = metrics.dynamic_tyre_load_ratio(np.stack([load, load]), np.array([3000.0, 1500.0]))
    np.testing.assert_allclose(ratios, [0.3 / math.sqrt(2), 0.6 / math.sqrt(2)], rtol=1e-12)


def test_travel_and_force_metrics():
    travel = np.array([0.01, -0.03, 0.02, 0.0])
    assert metrics.travel_peak(travel) == pytest.approx(0.03)
    assert metrics.travel_rms(travel) == pytest.approx(math.sqrt(0.0014 / 4))
    assert metrics.force_rms([3.0, -4.0]) == pytest.approx(math.sqrt(12.5))


def test_actuator_power_closed_form():
    t, force = _sine(2.0, 0.001, 5.0, amplitude=500.0)
    in_phase = 0.2 * np.sin(2 * np.pi * 2.0 * t)
    quadrature = 0.2 * np.cos(2 * np.pi * 2.0 * t)
    p = metrics.actuator_power(force, in_phase)
    assert p["power_mean_w"] == pytest.approx(50.0, rel=1e-9)
    assert p["power_mean_abs_w"] == pytest.approx(50.0, rel=1e-9)
    assert p["power_rms_w"] == pytest.approx(100.0 * math.sqrt(3 / 8), rel=1e-9)
    q = metrics.actuator_power(force, quadrature)
    assert q["power_mean_w"] == pytest.approx(0.0, abs=1e-9)
    assert q["power_mean_abs_w"] == pytest.approx(100.0 / math.pi, rel=1e-4)
    assert q["power_rms_w"] == pytest.approx(100.0 / (2 * math.sqrt(2)), rel=1e-9)


# --- peak and settling time ---------------------------------------------------------------------


def test_peak_returns_signed_extreme_max_and_min():
    p = metrics.peak([0.2, -0.9, 0.7, 0.1])
    assert (p.value, p.maximum, p.minimum, p.index) == (-0.9, 0.7, -0.9, 1)
    q = metrics.peak(np.array([[0.2, -0.9, 0.7], [1.0, -0.5, 0.0]]))
    np.testing.assert_array_equal(q.value, [-0.9, 1.0])
    np.testing.assert_array_equal(q.maximum, [0.7, 1.0])
    np.testing.assert_array_equal(q.minimum, [-0.9, -0.5])
    np.testing.assert_array_equal(q.index, [1, 0])


def test_settling_time_of_exponential_is_envelope_crossing():
    dt, sigma = 0.01, 1.3
    t = np.arange(1000) * dt
    expected = math.log(50.0) / sigma  # exp(-sigma t) = 0.02
    assert metrics.settling_time(np.exp(-sigma * t), dt) == pytest.approx(expected, abs=dt)


def test_settling_time_of_damped_sinusoid():
    dt, sigma, omega = 0.01, 0.8, 2 * np.pi * 1.7
    t = np.arange(1200) * dt
    x = -3.0 * np.exp(-sigma * t) * np.cos(omega * t)  # largest deviation 3 at t = 0
    t_envelope = math.log(50.0) / sigma
    # closed form: the last peak of |x| above the band, then the band crossing just after it
    last_peak = math.floor(t_envelope * omega / np.pi) * np.pi / omega
    envelope_ratio = lambda s: np.exp(-sigma * s) * abs(np.cos(omega * s)) - 0.02  # noqa: E731
    expected = brentq(envelope_ratio, last_peak, last_peak + np.pi / (2 * omega))
    result = metrics.settling_time(x, dt)
    assert result == pytest.approx(expected, abs=dt)
    assert t_envelope - np.pi / omega <= result <= t_envelope


def test_settling_time_is_measured_from_t0():
    dt = 0.01
    t = np.arange(800) * dt
    response = np.exp(-t) * np.sin(5 * t)
    delayed = np.concatenate([np.zeros(150), response])
    assert metrics.settling_time(delayed, dt, t0=1.5) == pytest.approx(
        metrics.settling_time(response, dt), abs=1e-9
    )


def test_settling_time_of_step_around_final_value():
    dt, sigma = 0.01, 2.0
    t = np.arange(1000) * dt
    step = 0.05 - 0.03 * np.exp(-sigma * t)  # from 0.02 to 0.05: largest deviation 0.03
    expected = math.log(50.0) / sigma
    assert metrics.settling_time(step, dt, final=0.05) == pytest.approx(expected, abs=dt)
    assert metrics.settling_time(step, dt, final="tail") == pytest.approx(expected, abs=dt)


def test_settling_time_never_leaves_and_not_settled():
    dt = 0.01
    assert metrics.settling_time(np.zeros(100), dt) == 0.0
    _, undamped = _sine(1.0, dt, 5.0)
    undamped[-1] = 1.0  # still outside the band at the end of the record
    assert math.isnan(metrics.settling_time(undamped, dt))
    t = np.arange(600) * dt
    batch = metrics.settling_time(np.stack([np.exp(-t), np.ones_like(t), np.zeros_like(t)]), dt)
    assert batch[0] == pytest.approx(math.log(50.0), abs=dt)
    assert math.isnan(batch[1]) and batch[2] == 0.0


def test_settling_time_band_changes_result():
    t = np.arange(1000) * 0.01
    assert metrics.settling_time(np.exp(-t), 0.01, band=0.1) == pytest.approx(
        math.log(10.0), abs=0.01
    )


# --- comfort band and summary -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("a_w", "label"),
    [
        (0.0, "not uncomfortable"),
        (0.3, "not uncomfortable"),
        (0.315, "a little uncomfortable"),
        (0.55, "a little uncomfortable to fairly uncomfortable"),
        (0.7, "fairly uncomfortable"),
        (1.2, "uncomfortable"),
        (1.8, "very uncomfortable"),
        (2.2, "very uncomfortable to extremely uncomfortable"),
        (3.0, "extremely uncomfortable"),
    ],
)
def test_comfort_band(a_w, label):
    assert metrics.comfort_band(a_w) == label


def _episode(n=1000, dt=0.01):
    t = np.arange(n) * dt
    return {
        "body_acc_mps2": 0.8 * np.sin(2 * np.pi * 1.2 * t),
        "dynamic_tyre_load_n": 400.0 * np.sin(2 * np.pi * 9.0 * t),
        "suspension_travel_m": 0.02 * np.cos(2 * np.pi * 1.2 * t),
        "actuator_force_n": 150.0 * np.sin(2 * np.pi * 1.2 * t),
        "dt": dt,
        "static_tyre_load_n": 4000.0,
        "travel_limit_m": 0.1,
    }


def test_summarize_matches_the_single_metrics():
    ep = _episode()
    out = metrics.summarize(**ep)
    assert "camber_rms_deg" not in out and "power_mean_abs_w" not in out
    acc = ep["body_acc_mps2"]
    assert out["acc_rms"] == pytest.approx(0.8 / math.sqrt(2), rel=1e-9)
    assert out["acc_wk_rms"] == pytest.approx(metrics.weighted_rms_acceleration(acc, 0.01))
    assert out["vdv"] == pytest.approx(metrics.vdv(acc, 0.01))
    assert out["tyre_load_ratio_rms"] == pytest.approx(0.1 / math.sqrt(2), rel=1e-9)
    assert out["tyre_load_ratio_peak"] == pytest.approx(0.1, rel=1e-3)
    assert out["travel_peak_m"] == pytest.approx(0.02)
    assert out["travel_peak_ratio"] == pytest.approx(0.2)
    assert out["force_rms_n"] == pytest.approx(150.0 / math.sqrt(2), rel=1e-9)
    assert all(isinstance(v, float) for v in out.values())


def test_summarize_optional_signals_and_batch():
    ep = _episode()
    n = ep["body_acc_mps2"].shape[-1]
    ep["strut_rate_mps"] = np.full(n, 0.1)
    ep["camber_deg"] = np.full(n, -0.5)
    single = metrics.summarize(**ep)
    assert single["camber_rms_deg"] == pytest.approx(0.5)
    assert single["power_mean_abs_w"] == pytest.approx(0.1 * 150.0 * 2 / math.pi, rel=1e-2)
    batch = {k: np.stack([v, v]) if isinstance(v, np.ndarray) else v for k, v in ep.items()}
    out = metrics.summarize(**batch)
    assert set(out) == set(single)
    for key, value in out.items():
        np.testing.assert_allclose(value, [single[key]] * 2, err_msg=key)


# --- bad input ----------------------------------------------------------------------------------


@pytest.mark.parametrize("dt", [0.0, -0.01, math.nan])
def test_bad_dt_raises_naming_dt(dt):
    x = np.ones(50)
    for call in (
        lambda: metrics.wk_weight(x, dt),
        lambda: metrics.weighted_rms_acceleration(x, dt),
        lambda: metrics.vdv(x, dt),
        lambda: metrics.settling_time(x, dt),
        lambda: metrics.summarize(**{**_episode(), "dt": dt}),
    ):
        with pytest.raises(ValueError, match="dt"):
            call()


@pytest.mark.parametrize("band", [0.0, 1.0, -0.02, 1.5])
def test_bad_band_raises_naming_band(band):
    with pytest.raises(ValueError, match="band"):
        metrics.settling_time(np.ones(10), 0.01, band=band)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda e: metrics.rms(e), "x"),
        (lambda e: metrics.crest_factor(e), "x"),
        (lambda e: metrics.wk_weight(e, 0.01), "signal"),
        (lambda e: metrics.vdv(e, 0.01), "acc"),
        (lambda e: metrics.weighted_rms_acceleration(e, 0.01), "acc"),
        (lambda e: metrics.dynamic_tyre_load_ratio(e, 1.0), "dynamic_tyre_load_n"),
        (lambda e: metrics.travel_peak(e), "travel_m"),
        (lambda e: metrics.force_rms(e), "force_n"),
        (lambda e: metrics.peak(e), "signal"),
        (lambda e: metrics.settling_time(e, 0.01), "signal"),
        (lambda e: metrics.summarize(**{**_episode(), "body_acc_mps2": e}), "body_acc_mps2"),
    ],
)
def test_empty_signal_raises_naming_argument(call, name):
    with pytest.raises(ValueError, match=f"^{name} "):
        call(np.array([]))


def test_other_bad_arguments_raise_naming_them():
    x = np.ones(10)
    with pytest.raises(ValueError, match="static_load_n"):
        metrics.dynamic_tyre_load_ratio(x, 0.0)
    with pytest.raises(ValueError, match="final"):
        metrics.settling_time(x, 0.01, final="last")
    with pytest.raises(ValueError, match="t0"):
        metrics.settling_time(x, 0.01, t0=0.5)
    with pytest.raises(ValueError, match="a_w"):
        metrics.comfort_band(-0.1)
    with pytest.raises(ValueError, match="strut_rate_mps"):
        metrics.actuator_power(x, np.ones(9))
    with pytest.raises(ValueError, match="travel_limit_m"):
        metrics.summarize(**{**_episode(), "travel_limit_m": 0.0})
    with pytest.raises(ValueError, match="camber_deg"):
        metrics.summarize(**_episode(), camber_deg=np.ones(3))
