"""McPherson parameters: presets, derived constants and rejection of bad input."""

import dataclasses
import re

import numpy as np
import pytest

from macpherson_gym.models import mcpherson

HUREL_TABLE = {  # mcpherson-model.md section 2
    "q_y": 0.0, "q_z": 0.0, "p_y": 0.2490, "p_z": -0.0608, "c_y": 0.3721, "c_z": 0.0275,
    "m_y": 0.1074, "m_z": 0.5825, "wheel_radius": 0.29, "ms": 453.0, "mu": 71.0, "Iu": 0.021,
    "ks": 17_658.0, "cs": 1_950.0, "kt": 183_887.0, "ct": 2_500.0, "kl": 50_000.0, "cl": 2_500.0,
}  # fmt: skip


def test_presets_hold_the_design_values():
    hurel, ride = mcpherson.preset("hurel2013"), mcpherson.preset("ride")
    for name, value in HUREL_TABLE.items():
        assert getattr(hurel, name) == value, name
    assert ride == hurel.replace(ct=300.0)
    assert mcpherson.McPhersonParams() == ride
    assert (hurel.travel_limit_m, hurel.bump_stop_stiffness) == (0.1, 500_000.0)
    assert set(mcpherson.PRESETS) == {"hurel2013", "ride"}


def test_derived_constants():
    p = mcpherson.preset("hurel2013")
    assert p.static_tyre_load_n == pytest.approx((453 + 71) * 9.81)
    assert p.static_tyre_deflection_m == pytest.approx(p.static_tyre_load_n / 183_887.0)
    assert p.strut_preload_n == pytest.approx(5216.263, abs=1e-3)  # [N] spring in compression
    assert p.design_strut_length_m == pytest.approx(2 / 3 * np.hypot(0.2490 - 0.1074, 0.6433))
    assert p.strut_free_length_m == pytest.approx(0.73454, abs=1e-5)
    # domain randomisation: derived constants follow the drawn values
    heavy = p.replace(ms=np.array([453.0, 600.0]))
    assert heavy.strut_preload_n[1] > heavy.strut_preload_n[0] == pytest.approx(p.strut_preload_n)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"ms": -1.0}, "ms"),
        ({"mu": 0.0}, "mu"),
        ({"Iu": -0.1}, "Iu"),
        ({"ks": 0.0}, "ks"),
        ({"kt": np.array([1e5, -1.0])}, "kt"),
        ({"cs": -1.0}, "cs"),
        ({"ct": np.nan}, "ct"),
        ({"wheel_radius": 0.0}, "wheel_radius"),
        ({"c_y": np.inf}, "c_y"),
        ({"p_y": 0.0, "p_z": 0.0}, "p_y, p_z"),  # zero-length control arm
        ({"m_y": 0.2490, "m_z": -0.0608}, "m_y, m_z"),  # top mount on the ball joint
        ({"m_y": 0.4980, "m_z": -0.1216}, "m_y, m_z"),  # M, P, Q collinear
        ({"p_y": -0.2490}, "p_y, p_z"),  # arm pointing inboard: travel falls as it turns up
        ({"travel_limit_m": 0.0}, "travel_limit_m"),
        ({"travel_limit_m": 0.17}, "travel_limit_m"),  # beyond the linkage's range / 1.5
        ({"bump_stop_stiffness": -5.0}, "bump_stop_stiffness"),
    ],
)
def test_bad_parameters_raise_naming_the_field(changes, field):
    with pytest.raises(ValueError, match=re.escape(field)):
        mcpherson.preset("ride").replace(**changes)


def test_unknown_names_raise():
    with pytest.raises(ValueError, match="preset"):
        mcpherson.preset("swift")
    with pytest.raises(ValueError, match="msass"):
        mcpherson.preset("ride").replace(msass=400.0)


def test_params_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        mcpherson.preset("ride").ms = 1.0  # type: ignore[misc]
