"""rl-zoo3's own sweep (``-optimize``) runs on the shipped PPO YAML with the ``train`` extra, to
its end: it writes its report CSV with pandas, which rl-zoo3 does not declare (the ``train``
extra does; without it each worker crashed there, after its trials)."""

import csv
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_rl_zoo3_optimize_writes_its_report(tmp_path):
    # one trial of 256 timesteps on 0.5 s episodes; seed 2 draws a cheap first sample (n_steps
    # 32, one epoch) from rl-zoo3's PPO space with Optuna 5, so the trial takes seconds
    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", "ppo", "--env",
           "macpherson_gym/QuarterCar-v0", "--gym-packages", "macpherson_gym",
           "--conf-file", str(ROOT / "train" / "hyperparams" / "ppo.yml"), "-optimize",
           "--n-trials", "1", "--max-total-trials", "1", "--n-jobs", "1", "-n", "256",
           "--storage", str(tmp_path / "study.log"), "--study-name", "zoo",
           "--env-kwargs", "duration_s:0.5", "--hyperparams", "n_envs:1", "--n-evaluations", "1",
           "--eval-episodes", "1", "--no-optim-plots", "--n-startup-trials", "1", "--seed", "2",
           "-f", str(tmp_path / "logs")]  # fmt: skip
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    res = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-3000:]
    (report,) = (tmp_path / "logs" / "ppo").glob("report_*.csv")
    with open(report) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 and rows[0]["state"] == "COMPLETE"
