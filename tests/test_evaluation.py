"""The evaluation suite and its helpers."""

import numpy as np
import pytest

from macpherson_gym import agents
from macpherson_gym.evaluation import EVAL_SEED_BASE, SUITE, evaluate, rollout
from tests import _reward_table as rt
from tests._reward_table import expected_terms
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


EPS = np.finfo(float).eps


def test_rollout_records_and_cost_match_rewards(env_id):
    """Every reward term recomputed from the recorded signals with the docstring's weights and
    scales, on a rollout that drives the actuator into both bump stops (actions past the
    limits, so the clipping shows in the effort term)."""
    env = make(env_id, duration_s=1.0)
    actions = iter(np.r_[np.full(40, 1.5), np.full(40, -1.5), np.linspace(-0.5, 0.5, 20)])
    out = rollout(env, lambda obs: np.array([next(actions)]), seed=0)
    assert out["reward"].shape == (100,) and str(out["failure"]) == ""
    np.testing.assert_array_equal(out["action"][:80], np.r_[np.full(40, 1.0), np.full(40, -1.0)])
    expected = expected_terms(env_id, out)
    travel = out["suspension_travel_m"]
    assert travel.max() > rt.TRAVEL_LIMIT_M and travel.min() < -rt.TRAVEL_LIMIT_M  # both stops hit
    assert set(expected) == {k[5:] for k in out if k.startswith("term_")}
    # the same float64 signals on both sides: a square, a quotient and a product each (the
    # scale (ms + mu) g one more), so each term agrees to a few roundings, 8 eps relative
    for name, want in expected.items():
        np.testing.assert_allclose(out[f"term_{name}"], want, rtol=8 * EPS, atol=0, err_msg=name)
        if rt.WEIGHTS[env_id][name] != 0.0:  # (v0: no camber on the quarter car, no contact_loss)
            assert np.any(want != 0.0), name  # the term really was exercised
    # the reward is their sum (6 additions of terms of one sign: 6 eps relative)
    np.testing.assert_allclose(out["reward"], sum(expected.values()), rtol=8 * EPS, atol=0)
    # a rollout of the LQR agent: actions within the limits, the same decomposition
    lqr = rollout(env, agents.make("lqr", env), seed=0)
    assert np.all(np.abs(lqr["action"]) <= 1.0) and str(lqr["failure"]) == ""
    np.testing.assert_allclose(
        lqr["reward"], sum(expected_terms(env_id, lqr).values()), rtol=8 * EPS, atol=0
    )
