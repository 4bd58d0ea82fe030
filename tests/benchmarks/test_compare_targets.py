"""The targets table: seed-paired ratios and their intervals, by hand on synthetic records."""

import numpy as np
import pytest

from benchmarks.compare_targets import paired_ratio, suite_ratio, targets_table

BASE = 1_000_000


def _records(costs_iso, cost_event):
    """Two ISO scenarios with len(costs_iso[0]) seeds each and one event (one seed)."""
    out = []
    for i, costs in enumerate(costs_iso):
        out += [{"scenario": f"ISO-{'AB'[i]}@10", "seed": BASE + 1000 * i + j, "cost": c,
                 "acc_wk_rms": c, "tyre_load_ratio_rms": 1.0, "travel_rms_m": c, "acc_rms": c}
                for j, c in enumerate(costs)]  # fmt: skip
    out.append({"scenario": "bump", "seed": BASE + 2000, "cost": cost_event, "acc_wk_rms": 1.0,
                "tyre_load_ratio_rms": 1.0, "travel_rms_m": 1.0, "acc_rms": 1.0})
    return out


def test_ratios_are_paired_by_seed():
    passive = _records([[2.0, 4.0, 8.0], [1.0, 2.0, 4.0]], 10.0)
    half = _records([[1.0, 2.0, 4.0], [0.5, 1.0, 2.0]], 5.0)
    mean, ci = paired_ratio(half, passive)
    assert mean == pytest.approx(0.5) and ci == pytest.approx(0.0, abs=1e-12)
    mean, ci = suite_ratio(half, passive, passive)
    assert mean == pytest.approx(0.5) and ci == pytest.approx(0.0, abs=1e-12)
    noisy = _records([[1.0, 3.0, 4.0], [0.5, 1.0, 2.0]], 10.0)
    per_seed = [np.mean([1.0 / 2.0, 0.5]), np.mean([3.0 / 4.0, 0.5]), np.mean([0.5, 0.5])]
    mean, ci = paired_ratio(noisy, passive)
    assert mean == pytest.approx(np.mean(per_seed)) and ci > 0.0


def test_table_lists_rl_and_preview_rows_only():
    passive = _records([[2.0, 4.0], [1.0, 2.0]], 10.0)
    results = {"passive": passive, "lqr": _records([[1.6, 3.2], [0.8, 1.6]], 9.0),
               "ppo": _records([[1.7, 3.3], [0.8, 1.7]], 8.0)}  # fmt: skip
    lines = targets_table("env", results)
    assert len(lines) == 5 and lines[-1].startswith("| ppo | ")
    assert targets_table("env", {"passive": passive, "lqr": passive}) == []
