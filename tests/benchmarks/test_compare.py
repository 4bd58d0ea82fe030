"""The comparison benchmark runs end to end (a small version) and writes its report."""

import os
import subprocess
import sys

import agents
from tests.conftest import ROOT


def test_compare_quick_writes_report(tmp_path):
    cmd = [sys.executable, "-m", "benchmarks.compare", "--suite", "v0", "--quick", "--envs",
           "macpherson_gym/QuarterCar-v0", "--seeds", "1", "--opt-evals", "4",
           "--opt-episodes", "1", "--out", str(tmp_path)]  # fmt: skip
    # a guard against a hang, not a speed check: ~110 s on 2 shared x86 cores, more on a slow
    # ARM runner or with a cold numba cache (every kernel compiled first)
    path = os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))  # benchmarks/
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=1800,
                         env={**os.environ, "PYTHONPATH": path})  # fmt: skip
    assert res.returncode == 0, res.stderr[-3000:]
    summary = (tmp_path / "summary.md").read_text()
    for name in ("passive", "passive_opt", "skyhook", "lqr", "lqr_preview"):
        assert f"| {name} |" in summary
    for algo in ("ppo", "sac"):  # shipped policies are evaluated, missing ones reported
        if list(agents.POLICY_DIR.glob(f"quartercar_v0_{algo}*.npz")):
            assert f"| {algo}" in summary
        else:
            assert f"no shipped {algo} policy" in res.stdout
    assert (tmp_path / "pareto.png").stat().st_size > 10_000
    assert (tmp_path / "bump.png").stat().st_size > 10_000
    assert (tmp_path / "scenarios.csv").read_text().count("\n") > 10
