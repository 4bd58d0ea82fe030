"""IRI (ASTM E1926) against closed forms and Sayers' published coefficients."""

import numpy as np
import pytest

from macpherson_gym import metrics
from macpherson_gym.iri import IRI_SPEED_MPS, golden_car, transition

#: Sayers' state-transition coefficients for a 250 mm sample interval (Sayers 1995, TRR 1501;
#: World Bank Technical Paper 46), as tabulated for hand-coded IRI programs.
ST_250 = [[0.9966071, 1.091514e-2, -2.083274e-3, 3.190145e-4],
          [-0.5563044, 0.9438768, -0.8324718, 5.064701e-2],
          [2.153176e-2, 2.126763e-3, 0.7508714, 8.221888e-3],
          [3.335013, 0.3376467, -39.12762, 0.4347564]]  # fmt: skip
PR_250 = [5.476107e-3, 1.388776, 0.2275968, 35.79262]


def test_transition_matrices_equal_sayers_published_values():
    st, pr = transition(0.25)
    np.testing.assert_allclose(st, ST_250, rtol=2e-6, atol=1e-9)
    np.testing.assert_allclose(pr, PR_250, rtol=2e-5)  # PR[0] is printed to 5e-6 of its value


def test_flat_and_constant_grade_give_zero():
    assert metrics.iri(np.zeros(1000), 0.05) == 0.0
    x = np.arange(0.0, 200.0, 0.1)
    assert metrics.iri(0.03 * x, 0.1) == pytest.approx(0.0, abs=1e-9)  # a 3 % grade


def test_iri_is_linear_in_amplitude_and_batches():
    rng = np.random.default_rng(1)
    z = np.cumsum(rng.normal(0.0, 1e-3, 4000))  # a rough random-walk road, 0.05 m apart
    base = metrics.iri(z, 0.05)
    assert base > 0.5
    batch = metrics.iri(np.stack([z, 3.0 * z, -z]), 0.05)
    np.testing.assert_allclose(batch, [base, 3.0 * base, base], rtol=1e-12)


def closed_form_iri(amplitude_m, wavelength_m, spacing_m):
    """Steady-state IRI [m/km] of a sinusoid: slope amplitude x moving-average gain x |H|."""
    nu = 1.0 / wavelength_m  # [cycles/m]
    base = max(1, int(0.25 / spacing_m + 0.5)) * spacing_m
    a, b, c = golden_car()
    s = 2j * np.pi * nu * IRI_SPEED_MPS
    h = abs(c @ np.linalg.solve(s * np.eye(4) - a, b))
    ma = abs(np.sinc(nu * base))  # np.sinc(x) = sin(pi x)/(pi x)
    hold = abs(np.sinc(nu * spacing_m))  # the slope held over each sample interval
    return 1e3 * (2.0 / np.pi) * amplitude_m * 2.0 * np.pi * nu * ma * hold * h


@pytest.mark.parametrize(
    ("wavelength_m", "spacing_m"),
    [(w, dx) for w in (1.0, 2.5, 5.0, 15.0, 30.0) for dx in (0.025, 0.1, 0.25) if w >= 20 * dx],
)
def test_long_sinusoids_match_the_golden_car_steady_state(wavelength_m, spacing_m):
    x = np.arange(0.0, 3000.0, spacing_m)
    z = 0.005 * np.sin(2.0 * np.pi * x / wavelength_m)
    expected = closed_form_iri(0.005, wavelength_m, spacing_m)
    segments = metrics.iri_segments(z, spacing_m, 150.0)  # whole wavelengths
    # after the start transient (the first segment) the steady state holds to the sampling of
    # |Z1 - Z3| (the mean of 20 or more samples a period of |sin|: <= 0.25 % off)
    assert segments[1:] == pytest.approx(expected, rel=3e-3)
    assert metrics.iri(z, spacing_m) == pytest.approx(expected, rel=5e-3)


def test_segments_and_errors():
    z = np.random.default_rng(2).normal(0.0, 1e-3, 2500)  # 250 m at 0.1 m
    seg = metrics.iri_segments(z, 0.1, 100.0)
    assert seg.shape == (2,)
    assert np.mean(seg) == pytest.approx(metrics.iri(z[:2002], 0.1), rel=0.05)
    with pytest.raises(ValueError, match="11"):
        metrics.iri(np.zeros(50), 0.1)
    with pytest.raises(ValueError, match="spacing_m"):
        metrics.iri(np.zeros(500), 0.0)
    with pytest.raises(ValueError, match="segment"):
        metrics.iri_segments(np.zeros(500), 0.1, 100.0)
