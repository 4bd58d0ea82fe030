"""Property-based checks (hypothesis) of invariants that must hold for any input."""

from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from macpherson_gym import roads
from macpherson_gym.actuator import applied_force
from macpherson_gym.rewards import RewardWeights, reward_terms

finite = st.floats(-1e3, 1e3, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(height=st.floats(-0.5, 0.5), rise=st.floats(1e-3, 2.0), speed=st.floats(1.0, 40.0),
       resolution=st.floats(0.0, 0.01))  # fmt: skip
def test_step_is_monotone_and_ends_at_its_height(height, rise, speed, resolution):
    x = np.linspace(0.0, 5.0, 2001)
    z, slope = roads.Step(height, start_m=1.0, rise_m=rise).realize(x, speed, None, resolution)
    assert np.all(np.diff(z) * np.sign(height) >= -1e-15)
    assert np.all(np.abs(z) <= abs(height) + 1e-15)
    assert np.all(slope * np.sign(height) >= 0.0)
    if 1.0 + max(rise, resolution * speed) < 5.0:
        assert z[-1] == np.float64(height) or abs(z[-1] - height) < 1e-12


@settings(max_examples=50, deadline=None)
@given(force=finite, rate=finite)
def test_semi_active_force_never_adds_energy(force, rate):
    f = applied_force(np.float64(force), np.float64(rate), semi_active=True)
    assert f * rate <= 0.0 and f in (force, 0.0)


@settings(max_examples=50, deadline=None)
@given(acc=finite, load=finite, camber=st.floats(-10, 10), travel=st.floats(-0.3, 0.3),
       action=st.floats(-1, 1), pen=st.floats(-0.05, 0.05))  # fmt: skip
def test_reward_terms_are_non_negative_and_scale_with_weights(acc, load, camber, travel, action,
                                                              pen):  # fmt: skip
    w = RewardWeights(comfort=1.0, handling=2.0, camber=0.5, travel=3.0, effort=0.1,
                      bump_stop=1.0, contact_loss=4.0)  # fmt: skip
    airborne = float(load <= -5000.0)  # off the road: the tyre carries nothing
    outputs = {"body_acc_mps2": acc, "dynamic_tyre_load_n": load, "camber_deg": camber,
               "suspension_travel_m": travel, "bump_stop_penetration_m": pen,
               "tyre_airborne": airborne}  # fmt: skip
    params = SimpleNamespace(static_tyre_load_n=5000.0, travel_limit_m=0.1)
    terms = reward_terms(w, outputs, action, params)
    double_w = RewardWeights(**{k: 2 * v for k, v in w.as_dict().items()})
    double = reward_terms(double_w, outputs, action, params)
    # the table of rewards.py, written here: weight * (signal / scale)**2 with the scales
    # 1 m/s^2, the static tyre load, 1 deg, the travel limit, the action itself, 0.01 m, 1
    expected = {"comfort": 1.0 * acc**2, "handling": 2.0 * (load / 5000.0) ** 2,
                "camber": 0.5 * camber**2, "travel": 3.0 * (travel / 0.1) ** 2,
                "effort": 0.1 * action**2, "bump_stop": 1.0 * (pen / 0.01) ** 2,
                "contact_loss": 4.0 * airborne}  # fmt: skip
    assert list(terms) == list(expected)
    for name, value in terms.items():
        assert value >= 0.0
        # a quotient, a square and a product on either side: 4 roundings, 8 eps relative
        assert abs(value - expected[name]) <= 8 * np.finfo(float).eps * expected[name], name
        assert double[name] == 2 * value or abs(double[name] - 2 * value) <= 1e-12 * value
