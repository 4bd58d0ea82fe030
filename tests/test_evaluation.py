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


def test_rollout_records_and_cost_match_rewards():
    env = make("macpherson_gym/McPherson-v0", duration_s=1.0)
    agent = agents.make("lqr", env)
    out = rollout(env, agent, seed=0)
    assert out["reward"].shape == (100,) and str(out["failure"]) == ""
    terms = sum(out[k] for k in out if k.startswith("term_"))
    np.testing.assert_allclose(terms, out["reward"], rtol=1e-12)
    assert np.all(np.abs(out["action"]) <= 1.0) and "camber_deg" in out
