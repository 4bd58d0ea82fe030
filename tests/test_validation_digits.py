"""The digits the validation writes (benchmarks.validation_digits) and where --quick writes."""

import math

import pytest

from benchmarks import validation
from benchmarks.validation_digits import DIFF_PCT_DECIMALS, DIGITS, rounded_rows, significant


def test_values_keep_six_significant_digits():
    assert DIGITS == 6 and DIFF_PCT_DECIMALS == 4
    assert significant(0.02675657087) == 0.0267566
    assert significant(-6195.142794) == -6195.14
    assert significant(0.0) == 0.0 and math.isnan(significant(float("nan")))


def test_differences_go_to_the_last_digit_of_their_operands():
    # the committed and a fresh MuJoCo run of one row (MuJoCo 4.0.x against 4.1.0): the
    # differences agreed to 1e-8..1e-5 relative only, and are the same once rounded
    rows = [
        {"model": "mujoco", "peak": 0.01406194542, "peak_diff_pct": -2.789061609e-05,
         "rms_diff_pct": 0.0007219516872, "max_abs_diff": 0.06674158224, "ours_max": 6771.49},
        {"model": "mujoco", "peak": 0.01406194542, "peak_diff_pct": -2.789210016e-05,
         "rms_diff_pct": 0.000721951471, "max_abs_diff": 0.06674158016, "ours_max": 6771.49},
    ]  # fmt: skip
    size = {"max_abs_diff": lambda r: r["ours_max"]}
    a, b = rounded_rows(rows, ("peak_diff_pct", "rms_diff_pct"), size)
    assert a == b
    assert a["peak_diff_pct"] == 0.0 and math.copysign(1.0, a["peak_diff_pct"]) == 1.0  # no -0
    assert a["rms_diff_pct"] == 0.0007 and a["max_abs_diff"] == 0.07 and a["model"] == "mujoco"


def test_quick_run_may_not_write_inside_results():
    with pytest.raises(SystemExit):
        validation.main(["--quick", "--out", "results/validation"])
