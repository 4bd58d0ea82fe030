"""The default reward weights still satisfy the calibration rule (SPEC §8) on fresh seeds."""

import pytest

import macpherson_gym
from benchmarks.calibrate_rewards import raw_term_means, weights_from_means
from tests.conftest import make


@pytest.mark.slow
@pytest.mark.parametrize("env_id", list(macpherson_gym._ENVS))
def test_default_weights_balance_comfort_and_handling(env_id):
    means = raw_term_means(env_id, episodes=6, seed=10_000)
    w = make(env_id).unwrapped.weights
    comfort = w.comfort * means["comfort"]
    assert 0.5 < w.handling * means["handling"] / comfort < 2.0
    assert 0.03 < w.travel * means["travel"] / comfort < 0.3
    if means["camber"] > 0:
        assert 0.03 < w.camber * means["camber"] / comfort < 0.3


def test_weights_from_means_rule():
    w = weights_from_means({"comfort": 2.0, "handling": 0.5, "travel": 0.1, "camber": 4.0,
                            "effort": 0.0, "bump_stop": 0.0})
    assert w == {"comfort": 1.0, "handling": 4.0, "travel": 2.0, "camber": 0.05,
                 "effort": 2.0, "bump_stop": 2.0}
