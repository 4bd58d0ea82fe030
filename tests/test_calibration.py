"""The default reward weights still satisfy the calibration rule (SPEC §8) on fresh seeds."""

import numpy as np
import pytest

import macpherson_gym
from benchmarks.calibrate_rewards import raw_term_means, weights_from_means
from macpherson_gym.evaluation import rollout
from tests import _reward_table as rt
from tests.conftest import make


def _raw_means(env_id, episodes, seed):
    """Mean squared quantities of the passive car over ``episodes`` default episodes, from the
    recorded signals and the scales written in ``tests._reward_table`` (not from the infos'
    reward terms, which share the package's scales)."""
    env = make(env_id)
    runs = [rt.raw_quantities(env_id, rollout(env, None, seed=seed + ep)) for ep in range(episodes)]
    return {name: float(np.mean(np.concatenate([r[name] for r in runs]))) for name in runs[0]}


@pytest.mark.slow
@pytest.mark.parametrize("env_id", list(macpherson_gym._ENVS))
def test_default_weights_balance_comfort_and_handling(env_id):
    means = _raw_means(env_id, episodes=6, seed=10_000)
    w = rt.WEIGHTS[env_id]  # the docstring's table
    assert make(env_id).unwrapped.weights.as_dict() == {**w, "failure": 100.0}
    comfort = w["comfort"] * means["comfort"]
    # the rule: handling = comfort, travel and camber a tenth of it, on the calibration seeds;
    # 6 fresh episodes scatter by tens of per cent (bands of a factor 2 around the target)
    assert 0.5 < w["handling"] * means["handling"] / comfort < 2.0
    assert 0.03 < w["travel"] * means["travel"] / comfort < 0.3
    if env_id == rt.MCPHERSON:
        assert 0.03 < w["camber"] * means["camber"] / comfort < 0.3
    else:
        assert means["camber"] == 0.0 and w["camber"] == 0.0


@pytest.mark.parametrize("env_id", list(macpherson_gym._ENVS))
def test_raw_term_means_are_the_squared_quantities(env_id):
    """The calibration's means (from the infos' terms under unit weights) against the squared
    quantities recomputed from the signals, on one episode (n = 1000 steps). Each step agrees
    to a few roundings (8 eps); the two sums of n non-negative values, in different orders,
    to n eps relative."""
    ours = _raw_means(env_id, episodes=1, seed=7)
    theirs = raw_term_means(env_id, episodes=1, seed=7)
    assert set(theirs) == set(ours)
    for name, value in ours.items():
        assert theirs[name] == pytest.approx(value, rel=(8 + 1000) * np.finfo(float).eps, abs=0)


def test_weights_from_means_rule():
    w = weights_from_means(
        {
            "comfort": 2.0,
            "handling": 0.5,
            "travel": 0.1,
            "camber": 4.0,
            "effort": 0.0,
            "bump_stop": 0.0,
        }
    )
    assert w == {
        "comfort": 1.0,
        "handling": 4.0,
        "travel": 2.0,
        "camber": 0.05,
        "effort": 2.0,
        "bump_stop": 2.0,
    }
