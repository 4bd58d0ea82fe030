"""Parameter sweeps (benchmarks.sweep) and road specs (benchmarks.runs.parse_road)."""

import numpy as np
import pytest

from benchmarks import sweep
from benchmarks.runs import parse_road, run_env
from macpherson_gym.models.kernel_support import G
from macpherson_gym.roads import ISO8608, Bump, Step


def test_road_specs():
    assert parse_road("step") == Step()
    assert parse_road("bump:height=0.08,length=1.5") == Bump(0.08, 1.5)
    assert parse_road("iso:B").road_class == "B"
    assert isinstance(parse_road("iso:road_class=D,n_max=5"), ISO8608)
    for bad, match in (
        ("bumpy", "road must be one of"),
        ("bump:h=1", "unknown"),
        ("bump:0.1", "key=value"),
    ):
        with pytest.raises(ValueError, match=match):
            parse_road(bad)


def test_wheel_acceleration_from_the_momentum_balance_matches_the_velocity():
    run = run_env("QuarterCar-v0", Bump(0.03, 1.0), 10.0, 1.0, dt=0.002, substeps=1)
    numeric = np.gradient(run["wheel_vel_mps"], 0.002)
    big = np.abs(run["wheel_acc_mps2"]) > 5.0
    assert np.median(np.abs(numeric[big] / run["wheel_acc_mps2"][big] - 1.0)) < 0.02
    p = run["params"]
    balance = p.ms * run["body_acc_mps2"] + p.mu * run["wheel_acc_mps2"]
    np.testing.assert_allclose(balance, run["tyre_force_n"] - (p.ms + p.mu) * G, atol=1e-6)


@pytest.mark.parametrize(
    ("env_id", "param", "values"),
    [("macpherson_gym/QuarterCar-v0", "ks", "20000,36000"), ("McPherson-v0", "cs", "1000,3000")],
)
def test_sweep_writes_table_and_figure_for_both_envs(tmp_path, env_id, param, values):
    argv = [
        "--env",
        env_id,
        "--param",
        param,
        "--values",
        values,
        "--road",
        "step",
        "--duration",
        "1.5",
        "--out",
        str(tmp_path),
    ]
    text = sweep.main(argv)
    assert text.count("\n| ") == 3  # header, two values
    stems = {p.suffix for p in tmp_path.iterdir()}
    assert stems == {".csv", ".md", ".png"}


def test_sweep_value_changes_the_response():
    runs = sweep.sweep("QuarterCar-v0", "ks", [20000.0, 36000.0], Step(), 10.0, 1.5)
    rows = [sweep.metric_row(run, Step(), 10.0) for run in runs.values()]
    assert rows[1]["acc_peak"] > rows[0]["acc_peak"]  # a stiffer spring passes more of the step
    assert all(np.isfinite(r["acc_rms"]) for r in rows)


def test_unknown_parameter_names_the_fields():
    with pytest.raises(ValueError, match="param must be a field of QuarterCarParams"):
        sweep.sweep("QuarterCar-v0", "stiffness", [1.0], Step(), 10.0, 1.0)
