"""Tiny sweeps for the tests: trials of 128 timesteps on 0.5 s episodes, real storages."""

from __future__ import annotations

import json
import os
import pathlib
import re
import subprocess
import sys

import optuna
import yaml
from optuna.trial import TrialState
from stable_baselines3 import PPO

from train import config as cfg
from train import sweep

ROOT = pathlib.Path(__file__).resolve().parents[2]
ENV_ID = "macpherson_gym/QuarterCar-v0"
SPACE = {
    "learning_rate": {"type": "float", "low": 1e-4, "high": 1e-3, "log": True},
    "n_steps": {"type": "categorical", "choices": [32, 64]},
    "policy_kwargs.net_arch": {"type": "categorical", "choices": [[8], [4, 4]]},
}


def create(tmp_path: pathlib.Path, storage: str, trials: int, *extra: str) -> None:
    """``train.sweep create`` (in this process) of study ``tiny`` with a tiny space."""
    space = tmp_path / "space.yml"
    space.write_text(yaml.safe_dump(SPACE))
    sweep.main(["create", "--study", "tiny", "--storage", storage, "--algo", "ppo",
                "--env", ENV_ID, "--space", str(space), "--trials", str(trials),
                "--timesteps", "128", "--eval-freq", "64", "--eval-episodes", "1",
                "--env-kwargs", '{"duration_s": 0.5}', "--params", "n_envs:1", "batch_size:32",
                "--startup-trials", "1", "--warmup-steps", "0", *extra])  # fmt: skip


def workers(storage: str, runs: pathlib.Path, n: int) -> list[str]:
    """Run ``n`` ``train.sweep work`` processes at once until they end; their stdout."""
    cmd = [sys.executable, "-m", "train.sweep", "work", "--study", "tiny", "--storage", storage,
           "--runs-dir", str(runs)]  # fmt: skip
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(n)]  # fmt: skip
    outs = []
    for proc in procs:
        out, err = proc.communicate(timeout=600)
        assert proc.returncode == 0, out + err[-3000:]
        outs.append(out)
    return outs


def check_sweep(study: optuna.Study, runs: pathlib.Path, outs: list[str], trials: int) -> None:
    """The budget ran exactly once over all workers: trials 0 .. trials - 1 each finished, in
    its own run folder that says so; any other trial was refused (over_budget)."""
    budget = [t for t in study.get_trials() if t.number < trials]
    assert len(budget) == trials
    assert all(t.state in (TrialState.COMPLETE, TrialState.PRUNED) for t in budget)
    for t in study.get_trials():
        if t.number >= trials:
            assert t.state == TrialState.FAIL and t.user_attrs["over_budget"]
    folders = sorted(p.name for p in runs.iterdir())
    assert folders == [f"trial_{n:04d}" for n in range(trials)]
    for t in budget:
        run = runs / f"trial_{t.number:04d}"
        record = json.loads((run / "sweep.json").read_text())
        assert record["state"] == t.state.name.lower() and record["trial"] == t.number
        assert record["run_dir"] == t.user_attrs["run_dir"] == str(run.absolute())
        config = yaml.safe_load((run / "config.yml").read_text())
        assert config["hyperparams"]["learning_rate"] == t.params["learning_rate"]
        assert config["hyperparams"]["n_timesteps"] == 128 and config["eval_seeds"] == [2_000_000]
        assert (run / "command.txt").read_text().startswith("python -m train.train --algo ppo")
        if t.state == TrialState.COMPLETE:
            assert record["value"] == t.value
            assert json.loads((run / "metrics.json").read_text())["eval_cost_mean"] == t.value
        assert set(t.intermediate_values) <= {64, 128} and t.intermediate_values
    seeds = [int(re.search(r"sampler seed (\d+)", out).group(1)) for out in outs]
    assert len(set(seeds)) == len(seeds)  # each worker its own
    ran = [int(re.search(r"this worker ran (\d+)", out).group(1)) for out in outs]
    assert sum(ran) == trials


def check_best(capsys, storage: str, study: optuna.Study) -> None:
    """``best`` prints the YAML entry of the best complete trial and its run folder."""
    capsys.readouterr()
    sweep.main(["best", "--study", "tiny", "--storage", storage])
    out = capsys.readouterr().out
    entry = yaml.safe_load(out)[ENV_ID]
    best = study.best_trial
    assert entry["learning_rate"] == best.params["learning_rate"]
    assert entry["n_envs"] == 1 and entry["n_timesteps"] == 1e6  # the base entry's budget
    assert f"trial {best.number}, cost {best.value:.6g}" in out
    assert f"# run folder: {best.user_attrs['run_dir']} (on " in out
    hp = cfg.resolve(PPO, entry)  # what train.train reads from the shipped file
    assert hp.algo_kwargs["n_steps"] == best.params["n_steps"]
