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
    out.append(
        {
            "scenario": "bump",
            "seed": BASE + 2000,
            "cost": cost_event,
            "acc_wk_rms": 1.0,
            "tyre_load_ratio_rms": 1.0,
            "travel_rms_m": 1.0,
            "acc_rms": 1.0,
        }
    )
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
    # Student's half-width over 3 seeds: t(97.5 %, 2 dof) = 4.3027 (tables, 5 digits)
    assert ci == pytest.approx(4.3027 * np.std(per_seed, ddof=1) / np.sqrt(3), rel=2e-5)


def test_table_lists_rl_and_preview_rows_only():
    passive = _records([[2.0, 4.0], [1.0, 2.0]], 10.0)
    results = {"passive": passive, "lqr": _records([[1.6, 3.2], [0.8, 1.6]], 9.0),
               "ppo": _records([[1.7, 3.3], [0.8, 1.7]], 8.0)}  # fmt: skip
    lines = targets_table("env", results)
    assert len(lines) == 5 and lines[-1].startswith("| ppo | ")
    assert targets_table("env", {"passive": passive, "lqr": passive}) == []


T_975_1DOF = 12.7062  # Student t, 97.5 % quantile, 1 degree of freedom (t tables)


def test_table_cells_by_hand():
    """The ppo row of the table above, each cell computed by hand: the ratio seed by seed
    (seed ``j`` of ISO-A with seed ``j`` of ISO-B, the one-seed bump copied to both), the mean
    over the two seeds and Student's half-width ``t * s / sqrt(2)``, ``s = |r0 - r1| / sqrt(2)``.
    Printed to 3 decimals: +-5e-4 (the t quantile's 5 digits add < 1e-5)."""
    passive = _records([[2.0, 4.0], [1.0, 2.0]], 10.0)
    results = {"passive": passive, "lqr": _records([[1.6, 3.2], [0.8, 1.6]], 9.0),
               "ppo": _records([[1.7, 3.3], [0.8, 1.7]], 8.0)}  # fmt: skip

    def cell(r0, r1):
        return (r0 + r1) / 2, T_975_1DOF * abs(r0 - r1) / 2

    iso_lqr = cell((1.7 / 1.6 + 0.8 / 0.8) / 2, (3.3 / 3.2 + 1.7 / 1.6) / 2)  # 1.039 +- 0.099
    suite_lqr = cell(  # suite cost ratio to passive over LQR's, events included: 0.985 +- 0.064
        (1.7 / 2 + 0.8 / 1 + 8 / 10) / (1.6 / 2 + 0.8 / 1 + 9 / 10),
        (3.3 / 4 + 1.7 / 2 + 8 / 10) / (3.2 / 4 + 1.6 / 2 + 9 / 10),
    )
    iso_passive = cell((1.7 / 2 + 0.8 / 1) / 2, (3.3 / 4 + 1.7 / 2) / 2)  # 0.831 +- 0.079
    expected = [iso_lqr, suite_lqr, None, iso_passive, (1.0, 0.0), iso_passive, iso_passive]
    row = targets_table("env", results)[-1]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[0] == "ppo" and cells[3] == "-"  # no optimised passive in the results
    for got, want in zip(cells[1:], expected, strict=True):
        if want is None:
            continue
        mean, half = (float(v) for v in got.split("±"))
        assert abs(mean - want[0]) <= 5e-4 and abs(half - want[1]) <= 5e-4, (got, want)
