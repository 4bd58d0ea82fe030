"""The real training CLI in a subprocess, for each algorithm: a run folder, export, resume."""

import json
import pathlib
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import yaml

from macpherson_gym import agents
from train.train import main

ROOT = pathlib.Path(__file__).resolve().parents[2]
QUARTER_CAR = ["--algo", "ppo", "--env", "macpherson_gym/QuarterCar-v0"]
TINY = {  # a few hundred steps of tiny nets on 1 s episodes: (args, steps, eval every, resumed to)
    "ppo": (
        "--env macpherson_gym/QuarterCar-v0 --params n_steps:128 batch_size:64",
        512, 256, 768, '{"duration_s": 1.0}',
    ),
    "sac": (
        "--env macpherson_gym/McPherson-v0 --params learning_starts:100",
        300, 100, 400, '{"duration_s": 1.0, "preview": 3}',
    ),
}  # fmt: skip


def _cli(*args: str) -> None:
    cmd = [sys.executable, "-m", "train.train", *args]
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-4000:]


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_train_export_resume(tmp_path, algo):
    args, steps, every, resumed_to, env_kwargs = TINY[algo]
    run, shipped = tmp_path / "run", tmp_path / "shipped.npz"
    _cli("--algo", algo, *args.split(), "policy_kwargs:dict(net_arch=[16])",
         "--env-kwargs", env_kwargs, "--timesteps", str(steps), "--eval-freq", str(every),
         "--n-envs", "2", "--eval-episodes", "2", "--seed", "3", "--run-dir", str(run),
         "--export", str(shipped))  # fmt: skip
    files = "config.yml command.txt metrics.json model.zip vecnormalize.pkl policy.npz"
    files += " eval/evaluations.npz eval/best_model.zip monitor/train_0.monitor.csv"
    for name in files.split():
        assert (run / name).is_file(), name
    assert any((run / "tb").rglob("events.out.tfevents.*"))
    config = yaml.safe_load((run / "config.yml").read_text())
    metrics = json.loads((run / "metrics.json").read_text())
    assert config["algo"] == algo and config["seed"] == 3 and config["hyperparams"]["n_envs"] == 2
    assert metrics["timesteps"] == steps and len(metrics["eval_costs"]) == 2
    assert {"passive", "lqr"} <= set(metrics["levels"])
    assert (run / "command.txt").read_text().startswith(f"python -m train.train --algo {algo} ")

    env = gym.make(config["env_id"], **config["env_kwargs"])
    policy = agents.make(algo, env, path=shipped)
    assert policy.command.startswith("python -m train.train") and "--seed 3" in policy.command
    assert env.action_space.contains(policy.predict(env.reset(seed=0)[0])[0])

    _cli("--resume", str(run), "--timesteps", str(resumed_to), "--no-progress")
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["timesteps"] == resumed_to == metrics["trained_this_session"] + steps
    with np.load(run / "eval" / "evaluations.npz") as f:  # multiples of --eval-freq, resumed too
        assert list(f["timesteps"]) == list(range(every, resumed_to + 1, every))
    assert len((run / "command.txt").read_text().splitlines()) == 2
    assert (run / "monitor" / "train_1.monitor.csv").is_file()
    buffers = list((run / "checkpoints").glob("rl_model_replay_buffer_*"))
    assert len(buffers) == (1 if algo == "sac" else 0)


@pytest.mark.parametrize(
    "args, message",
    [
        (["--env-kwargs", '{"previwe": 5}'], "unknown env option"),
        (["--params", "policy_kwargs:dict(activation_fn=__import__('os'))"], "not allowed"),
        (["--params", "n_stepz:8"], "unknown PPO hyperparameters"),
        (["--vec", "native", "--timesteps", "0", "--seed", "5000"], "seed must be in"),
    ],
)
def test_cli_rejects_bad_input(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit, match="2"):
        main([*QUARTER_CAR, "--run-dir", str(tmp_path), *args])
    assert message in capsys.readouterr().err
    assert not (tmp_path / "config.yml").exists()


def test_resume_needs_a_run(tmp_path, capsys):
    with pytest.raises(SystemExit, match="2"):
        main(["--resume", str(tmp_path / "absent")])
    assert "no run folder" in capsys.readouterr().err
    with pytest.raises(SystemExit):  # argparse: the run's config fixes the seed
        main(["--resume", str(tmp_path), "--seed", "1"])
    with pytest.raises(SystemExit):  # argparse: a new run needs --algo and --env
        main(["--env", "macpherson_gym/QuarterCar-v0"])
