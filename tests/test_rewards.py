"""The reward's term table (``rewards.TERM_TABLE``) is the one definition of the reward."""

import gymnasium as gym
import numpy as np
import pytest

import macpherson_gym  # noqa: F401 (registers the envs)
from macpherson_gym.models.kernel_support import COMMON_PARAMS, OUTPUTS
from macpherson_gym.rewards import ACTION, TERM_TABLE, TERMS, RewardWeights, reward_terms
from tests import _reward_table as rt

EPS = np.finfo(float).eps


def test_every_term_names_a_signal_and_a_scale_the_kernels_have():
    for term in TERM_TABLE:
        assert term.signal == ACTION or term.signal in OUTPUTS, term
        assert term.scale in COMMON_PARAMS if isinstance(term.scale, str) else term.scale > 0.0
    assert [f for f in RewardWeights.__dataclass_fields__] == [*TERMS, "failure"]


ALL_MODELS = ["macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0",
              "macpherson_gym/QuarterCar-v1", "macpherson_gym/McPherson-v1"]  # fmt: skip


@pytest.mark.parametrize("env_id", ALL_MODELS)
def test_the_numpy_terms_equal_the_kernels_bit_for_bit(env_id):
    """``reward_terms`` on the step's signals as the infos give them (public API only; the
    bump-stop penetration from the travel and the +-0.1 m limit, as the kernel computes it)."""
    weights = {"camber": 0.5, "travel": 3.0, "effort": 0.2, "bump_stop": 2.0}
    env = gym.make(env_id, reward_weights=weights, road={"type": "Bump", "height": 0.12})
    env.reset(seed=3)
    core = env.unwrapped
    limit = 0.1  # [m] the bump stops of both presets (env docstrings)
    rng = np.random.default_rng(0)
    hits = 0
    for _ in range(200):
        action = rng.uniform(-1.5, 1.5, 1).astype(np.float32)  # float32: no cast in between
        _, reward, terminated, truncated, info = env.step(action)
        assert not (terminated or truncated)
        travel = info["suspension_travel_m"]
        outputs = {
            "body_acc_mps2": info["body_acc_mps2"],
            "dynamic_tyre_load_n": info["dynamic_tyre_load_n"],
            "camber_deg": info.get("camber_deg", 0.0),
            "suspension_travel_m": travel,
            "bump_stop_penetration_m": max(travel - limit, 0.0) - max(-limit - travel, 0.0),
            "tyre_airborne": float(info["tyre_force_n"] <= 0.0),
        }
        hits += outputs["bump_stop_penetration_m"] != 0.0
        clipped = min(max(float(action[0]), -1.0), 1.0)
        expected = reward_terms(core.weights, outputs, clipped, core.params)
        assert list(expected) == list(info["reward_terms"]) == list(TERMS)
        for name, value in expected.items():
            assert -value == info["reward_terms"][name], name
        assert sum(info["reward_terms"].values()) == reward
    assert hits > 0  # the bump-stop term was exercised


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
    # each term's row is its signal's row over the docstring's scale (written in the test)
    scales = {"comfort": ("body_acc_mps2", 1.0), "camber": ("camber_deg", 1.0),
              "handling": ("dynamic_tyre_load_n", rt.static_tyre_load_n(env_id)),
              "travel": ("suspension_travel_m", rt.TRAVEL_LIMIT_M)}  # fmt: skip
    for name, (signal, scale) in scales.items():
        if name in model.terms:  # one quotient each way (and (ms + mu) g): 4 eps of the row
            c_term, c_signal = model.terms[name][0], model.outputs[signal][0]
            np.testing.assert_allclose(c_term, c_signal / scale, rtol=0,
                                       atol=4 * EPS * np.abs(c_signal / scale).max())  # fmt: skip
    c_effort, d_effort, _ = model.terms["effort"]
    assert not np.any(c_effort) and d_effort.tolist() == [1.0]  # the action itself
