"""The reward's term table (``rewards.TERM_TABLE``) is the one definition of the reward."""

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401 (registers the envs)
from macpherson_gym.models.kernel_support import COMMON_PARAMS, OUTPUTS
from macpherson_gym.rewards import ACTION, TERM_TABLE, TERMS, RewardWeights, reward_terms


def test_every_term_names_a_signal_and_a_scale_the_kernels_have():
    for term in TERM_TABLE:
        assert term.signal == ACTION or term.signal in OUTPUTS, term
        assert term.scale in COMMON_PARAMS if isinstance(term.scale, str) else term.scale > 0.0
    assert [f for f in RewardWeights.__dataclass_fields__] == [*TERMS, "failure"]


@pytest.mark.parametrize("env_id", ["macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0"])
def test_the_numpy_terms_equal_the_kernels_bit_for_bit(env_id):
    weights = {"camber": 0.5, "travel": 3.0, "effort": 0.2, "bump_stop": 2.0}
    env = gym.make(env_id, reward_weights=weights, road={"type": "Bump", "height": 0.12})
    env.reset(seed=3)
    core = env.unwrapped
    rng = np.random.default_rng(0)
    for _ in range(200):
        _, reward, terminated, truncated, info = env.step(rng.uniform(-1.5, 1.5, 1))
        assert not (terminated or truncated)
        outputs = core._outputs(core.get_state()["x"], core._k)
        expected = reward_terms(core.weights, outputs, core._actions[0], core.params)
        assert list(expected) == list(info["reward_terms"]) == list(TERMS)
        for name, value in expected.items():
            assert -value == info["reward_terms"][name]
        assert sum(info["reward_terms"].values()) == reward


@pytest.mark.parametrize("env_id", ["macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0"])
def test_the_linear_model_takes_its_terms_from_the_table(env_id):
    env = gym.make(env_id)
    model = env.unwrapped.linear_model()
    has_camber = env.unwrapped.has_camber
    linear = [t.name for t in TERM_TABLE if t.linear and (has_camber or t.name != "camber")]
    assert list(model.terms) == linear
    travel = next(t for t in TERM_TABLE if t.name == "travel")
    c, _, _ = model.outputs[travel.signal]
    limit = float(env.unwrapped.params.travel_limit_m)
    np.testing.assert_array_equal(model.terms["travel"][0], c * (1.0 / limit))
