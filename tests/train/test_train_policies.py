"""train.policies: the linear path beside the MLP starts at zero, adds W x, and exports."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import macpherson_gym  # noqa: F401
from macpherson_gym.agents.policy import load_policy
from train import export
from train.policies import LinearMlpPolicy, policy_class
from train.train import main

ENV_ID = "macpherson_gym/QuarterCar-v1"
KWARGS = {"preview": 4, "preview_signal": "velocity", "duration_s": 0.5}


def _model(**kwargs):
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID, **KWARGS)]))
    venv.obs_rms.var = np.random.default_rng(1).uniform(0.1, 3.0, venv.observation_space.shape)
    return PPO(LinearMlpPolicy, venv, n_steps=64, batch_size=32, seed=0, device="cpu",
               policy_kwargs={"net_arch": [16, 16], **kwargs}), venv  # fmt: skip


def test_the_linear_path_starts_at_zero_and_adds_w_x():
    model, venv = _model()
    policy = model.policy
    head, hidden = policy.action_net, policy.mlp_extractor.hidden_dim_pi
    dim = venv.observation_space.shape[0]
    assert head.in_features == hidden + dim and torch.all(head.weight[:, hidden:] == 0)
    with torch.no_grad():
        head.weight[:, hidden:] = torch.randn(1, dim)
        x = torch.randn(7, dim)
        mlp = policy.mlp_extractor.policy_net(x) @ head.weight[:, :hidden].T + head.bias
        expected = mlp + x @ head.weight[:, hidden:].T
        mean = policy.get_distribution(x).distribution.mean
    torch.testing.assert_close(mean, expected)


def test_linear_path_exports_to_sb3_actions(tmp_path):
    model, venv = _model()
    with torch.no_grad():
        for p in model.policy.parameters():
            p.normal_(0.0, 0.5)
    path = export.export_policy(model, venv, tmp_path / "p.npz", env_id=ENV_ID, env_kwargs=KWARGS)
    policy = load_policy(path)  # the export's own check: SB3's actions to 1e-5
    hidden = model.policy.mlp_extractor.hidden_dim_pi
    assert policy.linear_w is not None and policy.weights[-1].shape == (1, hidden)
    assert export.max_action_error(model, venv, path, 512) < 1e-5


def test_only_named_policies_are_allowed():
    assert policy_class("ppo", "LinearMlpPolicy") is LinearMlpPolicy
    assert policy_class("ppo", "MlpPolicy") == "MlpPolicy"
    for algo, name in (("sac", "LinearMlpPolicy"), ("ppo", "os.system")):
        with pytest.raises(ValueError, match="policy must be one of"):
            policy_class(algo, name)


@pytest.mark.slow
def test_a_linear_path_run_exports_from_its_folder(tmp_path):
    run = tmp_path / "run"
    main(["--algo", "ppo", "--env", "macpherson_gym/McPhersonPreview-v1", "--run-dir", str(run),
          "--timesteps", "128",
          "--params", "n_steps:64", "batch_size:64", "policy:LinearMlpPolicy",
          "policy_kwargs:dict(net_arch=[8])", "--n-envs", "1", "--eval-freq", "0",
          "--eval-episodes", "1", "--no-progress", "--env-kwargs",
          '{"duration_s": 0.5, "preview_signal": "velocity"}'])  # fmt: skip
    again = export.export_run(run, tmp_path / "again.npz")  # weights only, no unpickling
    with np.load(run / "policy.npz") as a, np.load(again) as b:
        assert "linear_w" in a.files and np.array_equal(a["linear_w"], b["linear_w"])
