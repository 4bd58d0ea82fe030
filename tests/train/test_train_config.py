"""rl-zoo3-format hyperparameters: read safely, resolved for both algorithms and envs."""

import pytest
import torch.nn as nn
from stable_baselines3 import PPO, SAC

from train import config as cfg

ENV_IDS = ["macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0"]
ALGOS = {"ppo": PPO, "sac": SAC}


def test_safe_eval_reads_rl_zoo3_expressions():
    value = cfg.safe_eval(
        "dict(log_std_init=-2.5, activation_fn=nn.Tanh, "
        "net_arch=dict(pi=[64, 64], vf=[32]), ortho_init=False, x=(1, 'a'))"
    )
    assert value == {
        "log_std_init": -2.5,
        "activation_fn": nn.Tanh,
        "ortho_init": False,
        "net_arch": {"pi": [64, 64], "vf": [32]},
        "x": (1, "a"),
    }
    assert cfg.safe_eval("{'norm_obs': True, 'norm_reward': False}") == {
        "norm_obs": True,
        "norm_reward": False,
    }
    assert cfg.safe_eval("th.nn.ReLU") is nn.ReLU


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os')",
        "__import__('os').system('echo pwned')",
        "os.system('ls')",
        "open('/etc/passwd')",
        "nn.Module",
        "nn.Tanh.__class__",
        "().__class__.__bases__",
        "lambda: 1",
        "[x for x in range(3)]",
        "dict(**{'a': 1})",
        "{**{'a': 1}}",
        "1 + 2",
        "-'a'",
        "dict(1, 2)",
        "x = 1",
    ],
)
def test_safe_eval_rejects_code(text):
    with pytest.raises(ValueError, match="hyperparameter expression"):
        cfg.safe_eval(text)


@pytest.mark.parametrize("algo", sorted(ALGOS))
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_shipped_yaml_resolves(algo, env_id):
    raw = cfg.load_hyperparams(algo, env_id)
    assert {"n_envs", "n_timesteps", "policy", "normalize", "policy_kwargs"} <= set(raw)
    assert isinstance(raw["policy_kwargs"], str) and isinstance(raw["normalize"], str)
    hp = cfg.resolve(ALGOS[algo], raw)
    assert hp.n_envs >= 1 and hp.n_timesteps >= 100_000 and hp.policy == "MlpPolicy"
    assert hp.normalize["norm_obs"] is True and hp.normalize["gamma"] == raw["gamma"]
    assert isinstance(hp.algo_kwargs["policy_kwargs"], dict)


def test_a_malicious_yaml_is_rejected_without_running_it(tmp_path):
    marker = tmp_path / "pwned"
    path = tmp_path / "evil.yml"
    path.write_text(f"""macpherson_gym/QuarterCar-v0:
  n_timesteps: 1000
  policy_kwargs: "__import__('pathlib').Path('{marker}').touch()"
""")
    raw = cfg.load_hyperparams("ppo", "macpherson_gym/QuarterCar-v0", path)
    with pytest.raises(ValueError, match="not allowed"):
        cfg.resolve(PPO, raw)
    assert not marker.exists()


def test_resolve_rejects_unknown_and_unsupported_keys():
    with pytest.raises(ValueError, match="unknown PPO hyperparameters"):
        cfg.resolve(PPO, {"n_timesteps": 10, "n_stepz": 8})
    with pytest.raises(ValueError, match="not supported"):
        cfg.resolve(PPO, {"n_timesteps": 10, "frame_stack": 4})
    with pytest.raises(ValueError, match="lin_"):
        cfg.resolve(PPO, {"n_timesteps": 10, "learning_rate": "exp_1e-3"})
    with pytest.raises(ValueError, match="no hyperparameters"):
        cfg.load_hyperparams("ppo", "Pendulum-v1")


def test_schedules_and_overrides():
    hp = cfg.resolve(
        SAC,
        {
            "n_timesteps": 10,
            "learning_rate": "lin_1e-3",
            "train_freq": [1, "episode"],
            "normalize": True,
        },
    )
    assert hp.algo_kwargs["learning_rate"](0.5) == pytest.approx(5e-4)
    assert hp.algo_kwargs["train_freq"] == (1, "episode") and hp.normalize == {}
    over = cfg.parse_overrides(
        [
            "n_steps:128",
            "learning_rate:lin_3e-4",
            "train_freq:(8, 'step')",
            "policy_kwargs:dict(net_arch=[8])",
            "gamma:0.98",
        ]
    )
    assert over == {
        "n_steps": 128,
        "learning_rate": "lin_3e-4",
        "train_freq": [8, "step"],
        "policy_kwargs": "dict(net_arch=[8])",
        "gamma": 0.98,
    }
    with pytest.raises(ValueError):
        cfg.parse_overrides(["policy_kwargs:dict(activation_fn=__import__('os'))"])
    with pytest.raises(ValueError, match="key:value"):
        cfg.parse_overrides(["n_steps=128"])


def test_module_examples_run():
    import doctest

    import train.runs
    import train.train

    for module in (cfg, train.train, train.runs):
        assert doctest.testmod(module).failed == 0, module.__name__


def test_env_wrapper_forms_and_safety():
    from macpherson_gym.wrappers import PassiveRelativeReward

    name = "macpherson_gym.wrappers.PassiveRelativeReward"
    for value, kwargs in ((name, {}), ([{name: {"min_cost": 0.1}}], {"min_cost": 0.1})):
        hp = cfg.resolve(PPO, {"n_timesteps": 10, "env_wrapper": value})
        assert hp.env_wrappers == [(PassiveRelativeReward, kwargs)]
        assert "env_wrapper" not in hp.algo_kwargs
    with pytest.raises(ValueError, match="only wrappers of"):
        cfg.resolve(PPO, {"n_timesteps": 10, "env_wrapper": "os.system"})
    with pytest.raises(ValueError, match="not a gymnasium wrapper"):
        cfg.resolve(PPO, {"n_timesteps": 10, "env_wrapper": "macpherson_gym.wrappers.copy"})
