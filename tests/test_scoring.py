"""Aggregation of evaluation records."""

import numpy as np
import pytest
from scipy import stats

from macpherson_gym.scoring import mean_ci, normalised_score, ratio_to, suite_summary


def _recs(values):
    return [{"scenario": sc, "seed": s, "cost": v} for sc, seeds in values.items()
            for s, v in seeds.items()]  # fmt: skip


def test_mean_ci_student_t():
    v = [1.0, 2.0, 4.0]
    mean, half = mean_ci(v)
    assert mean == pytest.approx(7 / 3)
    assert half == pytest.approx(stats.t.ppf(0.975, 2) * np.std(v, ddof=1) / np.sqrt(3))
    assert mean_ci([5.0]) == (5.0, 0.0)
    with pytest.raises(ValueError):
        mean_ci([])


def test_paired_ratios_and_scores():
    passive = _recs({"a": {1: 2.0, 2: 4.0}})
    lqr = _recs({"a": {1: 1.0, 2: 3.0}})
    own = _recs({"a": {1: 1.5, 2: 3.5}})
    assert ratio_to(own, passive, "cost") == {"a": [0.75, 0.875]}
    assert normalised_score(own, passive, lqr) == {"a": [0.5, 0.5]}
    assert normalised_score(lqr, passive, lqr) == {"a": [1.0, 1.0]}


def test_suite_is_mean_of_ratios_not_sum():
    passive = _recs({"smooth": {1: 0.01}, "rough": {1: 100.0}})
    lqr = _recs({"smooth": {1: 0.005}, "rough": {1: 90.0}})
    rows = suite_summary({"passive": passive, "lqr": lqr}, ["cost"])
    suite = next(r for r in rows if r["controller"] == "lqr" and r["scenario"] == "suite")
    assert suite["cost_ratio"] == pytest.approx((0.5 + 0.9) / 2)
    assert suite["score"] == pytest.approx(1.0)
    passive_suite = next(
        r for r in rows if r["controller"] == "passive" and r["scenario"] == "suite"
    )
    assert passive_suite["score"] == pytest.approx(0.0)


# ----- stored reference costs ---------------------------------------------------------------
@pytest.mark.parametrize(
    ("env_id", "controller", "scenario_index", "seed_offset"),
    [
        ("macpherson_gym/QuarterCar-v0", "passive", 7, 3),  # ISO-C@20, fourth road seed
        ("macpherson_gym/McPherson-v0", "lqr", 0, 1),  # ISO-A@10, second road seed
        ("macpherson_gym/McPherson-v0", "passive", 13, 0),  # bump-5cm@10
    ],
)
def test_stored_reference_costs_are_recomputed_by_a_rollout(
    env_id, controller, scenario_index, seed_offset
):
    import gymnasium as gym

    from macpherson_gym import agents
    from macpherson_gym.evaluation import EVAL_SEED_BASE, SUITE, episode_metrics, rollout
    from macpherson_gym.scoring import reference_costs

    sc = SUITE[scenario_index]
    seed = EVAL_SEED_BASE + 1000 * scenario_index + seed_offset
    env = gym.make(env_id, road=sc.road, speed=sc.speed_mps, duration_s=sc.duration_s)
    cost = episode_metrics(env, rollout(env, agents.make(controller, env), seed=seed), sc)["cost"]
    assert cost == pytest.approx(reference_costs(env_id, controller)[sc.name][seed], rel=1e-9)


def test_suite_score_is_0_for_passive_1_for_lqr_and_needs_the_whole_suite():
    from macpherson_gym.scoring import reference_costs, suite_cost, suite_score

    env_id = "macpherson_gym/QuarterCar-v0"
    passive, lqr = (_recs(reference_costs(env_id, n)) for n in ("passive", "lqr"))
    assert suite_cost(passive, env_id) == 1.0
    assert suite_score(passive, env_id) == 0.0
    assert suite_score(lqr, env_id) == pytest.approx(1.0, rel=1e-12)
    halved = [dict(r, cost=0.5 * r["cost"]) for r in passive]
    assert suite_cost(halved, env_id) == pytest.approx(0.5, rel=1e-12)
    with pytest.raises(ValueError, match="missing"):
        suite_cost(passive[1:], env_id)
    with pytest.raises(ValueError, match="once each"):
        suite_cost(passive + passive[:1], env_id)
    with pytest.raises(ValueError, match="env_id"):
        reference_costs("CartPole-v1")
