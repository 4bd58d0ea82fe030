"""Our McPherson model against MuJoCo (small, fast cases of ``python -m benchmarks.validation``)."""

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")  # the `validation` extra, installed in CI

from benchmarks import validation_cases as vc  # noqa: E402
from benchmarks import validation_mujoco as vm  # noqa: E402
from macpherson_gym.models import mcpherson  # noqa: E402
from macpherson_gym.models.mcpherson_loads import LOAD_NAMES, component_loads  # noqa: E402
from macpherson_gym.roads import Bump  # noqa: E402

HUREL = mcpherson.preset("hurel2013")
FAST = vm.SolverSettings(timestep_s=0.001)  # solref 2 ms: still micrometres of stretch


@pytest.fixture(scope="module")
def bump_runs():
    """5 cm x 1 m bump at 10 m/s (the tyre lifts off briefly), 1.5 s, sampled every 2 ms."""
    case = vc.Case("bump", Bump(0.05, 1.0), 10.0)
    runs = vc.run_case(case, HUREL, duration_s=1.5, settings=FAST, models=("ours", "mujoco"))
    return case, runs


def test_design_pose_is_mujocos_equilibrium_with_the_same_loads():
    car = vm.MuJoCoCar(HUREL, vm.TIGHT)
    with car.installed():
        at_rest = car.sample()
    assert mujoco.get_mjcb_passive() is None  # the global callback is cleared again
    # a soft constraint at zero stretch passes (1 - 1e-4) of the rigid force: a tiny residue
    assert abs(at_rest["body_acc_mps2"]) < 1e-3  # [m/s^2]
    assert np.max(np.abs(car.data.qacc)) < 1e-2  # [m/s^2, rad/s^2]
    # the tyre carries the quarter car's weight, (ms + mu) g, written here with the hurel2013
    # masses (453 kg and 71 kg) and the models' g = 9.81 (kt times the static deflection W / kt:
    # a few roundings)
    assert (HUREL.ms, HUREL.mu) == (453.0, 71.0)
    assert at_rest["tyre_force_n"] == pytest.approx((453.0 + 71.0) * 9.81, rel=1e-12)
    ours = component_loads(np.zeros(4), 0.0, 0.0, 0.0, HUREL)
    for key in LOAD_NAMES:
        assert at_rest[key] == pytest.approx(float(ours[key]), rel=2e-4), key
    assert abs(at_rest["strut_moment_about_m_nm"]) < 1e-6 * abs(at_rest["strut_moment_nm"]) + 1e-6


def test_kinematic_sweep_matches_the_closed_form():
    travel = np.linspace(-0.1, 0.1, 7)
    mj = vm.kinematic_sweep(HUREL, travel, FAST)
    np.testing.assert_allclose(mj["suspension_travel_m"], travel, atol=1e-4)
    ours = mcpherson.kinematics(mj["suspension_travel_m"], HUREL)
    assert np.max(np.abs(mj["camber_deg"] - ours["camber_deg"])) < 1e-6  # target 0.05 deg
    for key in ("track_change_m", "strut_length_change_m"):
        assert np.max(np.abs(mj[key] - ours[key])) < 1e-7, key  # target 0.5 mm
    assert np.max(np.abs(mj["constraint_violation_m"])) < 1e-8


def test_bump_peaks_settling_and_histories_agree(bump_runs):
    case, runs = bump_runs
    assert np.max(np.abs(runs["mujoco"]["constraint_violation_m"])) < 50e-6  # [m]
    rows = vc.compare(runs, case)
    for row in (r for r in rows if r["model"] == "mujoco"):
        assert abs(row["peak_diff_pct"]) < 0.1, row  # target 2 %
        assert abs(row["rms_diff_pct"]) < 0.2, row
    # the body acceleration settles inside the run; the displacement needs longer
    acc = [r for r in rows if r["model"] == "mujoco" and r["signal"] == "body_acc_mps2"][0]
    assert abs(acc["settling_diff_pct"]) < 0.5  # target 5 %


def test_component_loads_agree_with_mujocos_constraint_forces(bump_runs):
    case, runs = bump_runs
    for row in vc.load_rows(runs, case):
        assert row["max_abs_diff_pct_of_range"] < 1.0, row
    # the strut's whole action passes through the top mount: no moment about M in MuJoCo
    moment_m = runs["mujoco"]["strut_moment_about_m_nm"]
    assert np.max(np.abs(moment_m)) < 1e-3 * np.max(np.abs(runs["mujoco"]["strut_moment_nm"]))


def test_default_softness_sags_by_about_a_millimetre():
    """MuJoCo's default solref/solimp let the arm stretch under the static load."""
    rest = vm.MuJoCoCar(HUREL, vm.MUJOCO_DEFAULTS).run(1.0, 0.01)
    tight = vm.MuJoCoCar(HUREL, vm.TIGHT).run(1.0, 0.01)
    assert 0.3e-3 < rest["constraint_violation_m"][-1] < 3e-3
    assert abs(tight["constraint_violation_m"][-1]) < 1e-6


def test_sample_times_must_be_whole_steps():
    with pytest.raises(ValueError, match="whole number"):
        vm.MuJoCoCar(HUREL, vm.TIGHT).run(0.1, 0.0007)
