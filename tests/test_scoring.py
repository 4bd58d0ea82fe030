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
