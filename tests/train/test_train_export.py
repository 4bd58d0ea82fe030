"""Export to the numpy schema: SB3's deterministic actions to 1e-5, and clear errors."""

import json
import pathlib
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import torch
import torch.nn as nn
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from macpherson_gym import agents
from macpherson_gym.agents.policy import PolicyFileError, load_policy
from train import export

ENV_ID = "macpherson_gym/McPherson-v0"
ENV_KWARGS = {"preview": 3, "duration_s": 1.0}
ALGOS = {"ppo": PPO, "sac": SAC}


def _model(algo: str, policy_kwargs: dict | None = None, **algo_kwargs):
    venv = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID, **ENV_KWARGS)]), gamma=0.99)
    rng = np.random.default_rng(1)
    dim = venv.observation_space.shape[0]
    venv.obs_rms.mean = rng.normal(0.0, 0.5, dim)  # statistics far from (0, 1)
    venv.obs_rms.var = rng.uniform(0.05, 4.0, dim)
    kwargs = {"buffer_size": 100} if algo == "sac" else {"n_steps": 64, "batch_size": 32}
    model = ALGOS[algo](
        "MlpPolicy",
        venv,
        seed=0,
        device="cpu",
        **kwargs,
        **algo_kwargs,
        policy_kwargs=policy_kwargs or {"net_arch": [16, 16]},
    )
    with torch.no_grad():  # weights large enough that the clip / tanh bounds are reached
        for p in model.policy.parameters():
            p.normal_(0.0, 0.5)
    return model, venv


@pytest.mark.parametrize("algo", sorted(ALGOS))
def test_export_gives_sb3_deterministic_actions(tmp_path, algo):
    model, venv = _model(algo)
    path = export.export_policy(
        model,
        venv,
        tmp_path / "p.npz",
        env_id=ENV_ID,
        env_kwargs=ENV_KWARGS,
        command="python -m train.train ...",
        n_check=0,
    )
    rng = np.random.default_rng(2)
    obs = venv.obs_rms.mean + np.sqrt(venv.obs_rms.var) * 3 * rng.standard_normal((500, 9))
    obs = obs.astype(np.float32)
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    policy = load_policy(path)
    actual, _ = policy.predict(obs)
    np.testing.assert_allclose(actual, expected, atol=1e-5, rtol=0)
    assert np.mean(np.abs(expected) > 0.99) > 0.05  # the bounds are exercised
    single, _ = policy.predict(obs[0])
    np.testing.assert_allclose(single, expected[0], atol=1e-5, rtol=0)
    assert policy.algo == algo and policy.env_kwargs == ENV_KWARGS and policy.norm is not None
    env = gym.make(ENV_ID, **ENV_KWARGS)
    agent = agents.make(algo, env, path=path)  # torch-free evaluation path of the benchmark
    assert env.action_space.contains(agent.predict(env.reset(seed=0)[0])[0])


def test_sac_with_gsde_exports_its_mean_clip(tmp_path):
    model, venv = _model("sac", {"net_arch": [16, 16], "log_std_init": -3.0}, use_sde=True)
    path = export.export_policy(model, venv, tmp_path / "p.npz", env_id=ENV_ID, env_kwargs={})
    policy = load_policy(path)
    assert policy.mean_clip == 2.0  # SB3's clip_mean: tanh(2) = 0.964 is the largest action
    assert export.max_action_error(model, venv, path, 256) < 1e-5
    obs = venv.obs_rms.mean + np.sqrt(venv.obs_rms.var) * 3.0
    assert np.abs(policy.predict(obs.astype(np.float32))[0]).max() <= np.tanh(2.0) + 1e-12


def test_export_without_normalisation_and_its_own_check(tmp_path):
    model, _ = _model("ppo", {"net_arch": [8], "activation_fn": nn.ReLU})
    path = export.export_policy(model, None, tmp_path / "p.npz", env_id=ENV_ID, env_kwargs={})
    policy = load_policy(path)
    assert policy.norm is None and policy.meta["activation"] == "relu"
    assert export.max_action_error(model, None, path, 64) < 1e-5


def test_unsupported_policies_are_refused(tmp_path):
    model, venv = _model("ppo", {"net_arch": [8], "activation_fn": nn.ELU})
    with pytest.raises(export.ExportError, match="activations"):
        export.export_policy(model, venv, tmp_path / "p.npz", env_id=ENV_ID, env_kwargs={})


def _error_line(capsys, argv: list[str]) -> str:
    """The one ``error:`` line of ``python -m train.export argv`` (exit status 2)."""
    with pytest.raises(SystemExit, match="2"):
        export.main(argv)
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("error: "), err
    return err


def test_cli_errors_on_missing_and_corrupt_files(tmp_path, capsys):
    assert "no run folder or model" in _error_line(capsys, [str(tmp_path / "absent")])
    config = {"algo": "ppo", "env_id": ENV_ID, "env_kwargs": {}, "hyperparams": {}, "seed": 0,
              "eval_seeds": [2_000_000]}  # fmt: skip
    (tmp_path / "config.yml").write_text(json.dumps(config))
    (tmp_path / "model.zip").write_bytes(b"not a zip")
    assert "not a readable SB3 model" in _error_line(capsys, [str(tmp_path)])
    bad = tmp_path / "policy.npz"
    bad.write_bytes(b"PK\x03\x04 truncated")
    assert "not a readable .npz policy file" in _error_line(capsys, [str(bad)])
    with pytest.raises(PolicyFileError):
        agents.make("ppo", gym.make(ENV_ID), path=bad)
    res = subprocess.run(
        [sys.executable, "-m", "train.export", str(bad)], capture_output=True, text=True,
        cwd=pathlib.Path(__file__).resolve().parents[2],
    )  # fmt: skip
    assert res.returncode == 2 and "error:" in res.stderr and "Traceback" not in res.stderr


def test_action_scale_is_exported():
    from macpherson_gym.wrappers import ActionScale, PassiveRelativeReward

    assert export.action_scale_of([(PassiveRelativeReward, {}), (ActionScale, {"scale": 0.25})]) \
        == 0.25  # fmt: skip
    assert export.action_scale_of([]) == 1.0


def test_exported_actions_are_the_envs_behind_action_scale(tmp_path):
    model, venv = _model("sac")
    path = export.export_policy(model, venv, tmp_path / "p.npz", env_id=ENV_ID, env_kwargs={},
                                action_scale=0.25)  # fmt: skip
    policy = load_policy(path)
    assert policy.action_scale == 0.25
    assert export.max_action_error(model, venv, path, 256, 0.25) < 1e-5
    assert export.max_action_error(model, venv, path, 256) > 1e-3  # the scale is applied


def test_residual_export_gives_the_envs_actions(tmp_path):
    """Baseline plus SB3's action, clipped, as :class:`ResidualAction` makes the env's."""
    from macpherson_gym.agents.residual import ResidualAction

    model, venv = _model("ppo")
    wrapper = ResidualAction(gym.make(ENV_ID, **ENV_KWARGS), baseline="lqr_preview", scale=0.5)
    residual = {"baseline_gain": wrapper.gain, "residual_scale": np.asarray(0.5),
                "baseline": np.asarray("lqr_preview")}  # fmt: skip
    path = export.export_policy(model, venv, tmp_path / "p.npz", env_id=ENV_ID,
                                env_kwargs=ENV_KWARGS, residual=residual)  # fmt: skip
    assert export.max_action_error(model, venv, path, 256, residual=residual) < 1e-5
    assert export.max_action_error(model, venv, path, 256) > 1e-2  # the baseline is added
    obs = venv.obs_rms.mean.astype(np.float32)
    wrapper.reset(seed=0)
    wrapper.last_obs = obs
    expected = wrapper.action(model.predict(venv.normalize_obs(obs), deterministic=True)[0])
    np.testing.assert_allclose(load_policy(path).predict(obs)[0], expected, atol=1e-5)
