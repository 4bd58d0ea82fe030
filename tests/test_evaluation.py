"""The evaluation suite and its helpers."""

import numpy as np
import pytest

from macpherson_gym import agents
from macpherson_gym.evaluation import EVAL_SEED_BASE, SUITE, evaluate, rollout
from tests.conftest import make


def test_suite_is_versioned_and_complete():
    names = [s.name for s in SUITE]
    assert len(names) == len(set(names)) == 17
    assert {f"ISO-{c}@{v}" for c in "ABCD" for v in (10, 20, 30)} <= set(names)
    assert {"bump-5cm@5", "bump-5cm@10", "bump-10cm@5", "pothole-5cm@10", "step-5cm@10"} <= set(
        names
    )


def test_evaluate_is_seeded_apart_from_training_and_repeatable():
    sc = [s for s in SUITE if s.name in ("ISO-B@20", "bump-5cm@10")]
    a = evaluate(None, "macpherson_gym/QuarterCar-v0", scenarios=sc, n_seeds=2)
    b = evaluate(None, "macpherson_gym/QuarterCar-v0", scenarios=sc, n_seeds=2)
    assert [r["seed"] for r in a] == [r["seed"] for r in b]
    assert all(r["seed"] >= EVAL_SEED_BASE for r in a)
    assert len(a) == 3 and a == b


def test_policy_and_factory_are_exclusive():
    with pytest.raises(ValueError, match="not both"):
        evaluate(
            lambda o: np.zeros(1), "macpherson_gym/QuarterCar-v0", policy_factory=lambda e: None
        )


#: The Rewards tables of the env docstrings (envs/mcpherson.py, envs/quarter_car.py), written
#: here so that a wrong weight or scale in the package fails the test: weights (comfort,
#: handling, camber, travel, effort, bump_stop) and the masses the handling scale is made of.
DOCSTRING_WEIGHTS = {
    "macpherson_gym/McPherson-v0": (1.0, 34.8, 0.607, 7.95, 0.577, 0.577),
    "macpherson_gym/QuarterCar-v0": (1.0, 40.0, 0.0, 14.0, 0.896, 0.896),
}
#: ms, mu [kg] of the default presets ("ride": 453 and 71 kg; "swift": 422 and 87.5 kg, the
#: env docstrings' Description); the static tyre load is the quarter car's weight (ms + mu) g
MASSES_KG = {
    "macpherson_gym/McPherson-v0": (453.0, 71.0),
    "macpherson_gym/QuarterCar-v0": (422.0, 87.5),
}
GRAVITY = 9.81  # [m/s^2] the models' gravity (mcpherson-model.md), not standard 9.80665
TRAVEL_LIMIT_M = 0.1  # the bump stops act past +-0.1 m of travel (docstrings' Description)
BUMP_STOP_SCALE_M = 0.01  # the bump_stop row: "bump-stop penetration / 0.01 m"
EPS = np.finfo(float).eps


def _expected_terms(env_id, out):
    """The docstring's reward terms, ``-weight * (signal / scale)**2``, from the recorded
    physical signals."""
    w_comfort, w_handling, w_camber, w_travel, w_effort, w_bump = DOCSTRING_WEIGHTS[env_id]
    ms, mu = MASSES_KG[env_id]
    travel = out["suspension_travel_m"]
    # signed travel past either stop, from the travel itself (the info has no penetration)
    penetration = np.maximum(travel - TRAVEL_LIMIT_M, 0) - np.maximum(-travel - TRAVEL_LIMIT_M, 0)
    camber = out.get("camber_deg", np.zeros_like(travel))  # the quarter car has none
    return {
        "comfort": -w_comfort * (out["body_acc_mps2"] / 1.0) ** 2,
        "handling": -w_handling * (out["dynamic_tyre_load_n"] / ((ms + mu) * GRAVITY)) ** 2,
        "camber": -w_camber * (camber / 1.0) ** 2,
        "travel": -w_travel * (travel / TRAVEL_LIMIT_M) ** 2,
        "effort": -w_effort * out["action"] ** 2,
        "bump_stop": -w_bump * (penetration / BUMP_STOP_SCALE_M) ** 2,
    }


def test_rollout_records_and_cost_match_rewards(env_id):
    """Every reward term recomputed from the recorded signals with the docstring's weights and
    scales, on a rollout that drives the actuator into both bump stops (actions past the
    limits, so the clipping shows in the effort term)."""
    env = make(env_id, duration_s=1.0)
    actions = iter(np.r_[np.full(40, 1.5), np.full(40, -1.5), np.linspace(-0.5, 0.5, 20)])
    out = rollout(env, lambda obs: np.array([next(actions)]), seed=0)
    assert out["reward"].shape == (100,) and str(out["failure"]) == ""
    np.testing.assert_array_equal(out["action"][:80], np.r_[np.full(40, 1.0), np.full(40, -1.0)])
    expected = _expected_terms(env_id, out)
    travel = out["suspension_travel_m"]
    assert travel.max() > TRAVEL_LIMIT_M and travel.min() < -TRAVEL_LIMIT_M  # both stops hit
    assert set(expected) == {k[5:] for k in out if k.startswith("term_")}
    # the same float64 signals on both sides: a square, a quotient and a product each (the
    # scale (ms + mu) g one more), so each term agrees to a few roundings, 8 eps relative
    for name, want in expected.items():
        np.testing.assert_allclose(out[f"term_{name}"], want, rtol=8 * EPS, atol=0, err_msg=name)
        if name != "camber" or "McPherson" in env_id:
            assert np.any(want != 0.0), name  # the term really was exercised
    # the reward is their sum (6 additions of terms of one sign: 6 eps relative)
    np.testing.assert_allclose(out["reward"], sum(expected.values()), rtol=8 * EPS, atol=0)
    # a rollout of the LQR agent: actions within the limits, the same decomposition
    lqr = rollout(env, agents.make("lqr", env), seed=0)
    assert np.all(np.abs(lqr["action"]) <= 1.0) and str(lqr["failure"]) == ""
    np.testing.assert_allclose(
        lqr["reward"], sum(_expected_terms(env_id, lqr).values()), rtol=8 * EPS, atol=0
    )
