"""Search spaces are data, checked at create: names the algorithm takes, ranges in bounds."""

import math

import optuna
import pytest
from stable_baselines3 import PPO, SAC

from train import config as cfg
from train import sweep_space as sp


@pytest.mark.parametrize("algo, cls", [("ppo", PPO), ("sac", SAC)])
def test_the_shipped_spaces_are_valid_and_resolve(algo, cls):
    space = sp.check_space(cls, sp.load_space(sp.space_path(algo)))
    entry = cfg.load_hyperparams(algo, "macpherson_gym/QuarterCar-v0")
    trial = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=0)).ask()
    values = sp.suggest(trial, space)
    assert set(values) == set(space)
    for name, value in values.items():
        p = space[name]
        assert value in p.choices if p.kind == "categorical" else p.low <= value <= p.high
    hp = cfg.resolve(cls, sp.apply(entry, values))
    kwargs = hp.algo_kwargs["policy_kwargs"]
    for name, value in values.items():
        got = kwargs[name.split(".")[1]] if name.startswith("policy_kwargs.") else None
        assert got == value if got is not None else hp.algo_kwargs[name] == value


@pytest.mark.parametrize(
    "spec, message",
    [
        ({"n_stepz": {"type": "int", "low": 8, "high": 64}}, "n_stepz: not a hyperparameter"),
        ({"policy": {"type": "categorical", "choices": ["MlpPolicy"]}}, "policy: not a hyper"),
        ({"policy_kwargs.log_std": {"type": "float", "low": -3, "high": -1}},
         "policy_kwargs.log_std: not an argument"),
        ({"n_steps": {"type": "int", "low": 1, "high": 64}},
         "n_steps: low must be an integer in [2, inf], got 1"),
        ({"gamma": {"type": "float", "low": 0.9, "high": 1.5}},
         "gamma: high must be a number in (0, 1], got 1.5"),
        ({"learning_rate": {"type": "float", "low": 0.0, "high": 1e-3}},
         "learning_rate: low must be a number in (0, 1], got 0.0"),
        ({"n_epochs": {"type": "float", "low": 1.5, "high": 4}}, "n_epochs: low must be an int"),
        ({"n_epochs": {"type": "int", "low": 5, "high": 5}}, "low must be below high"),
        ({"ent_coef": {"type": "float", "low": 0.0, "high": 0.1, "log": True}}, "log needs low"),
        ({"clip_range": {"type": "float", "low": 0.1, "high": 0.3, "step": -0.1}}, "step must"),
        ({"batch_size": {"type": "categorical", "choices": [64, 1]}},
         "batch_size: each choice must be an integer in [2, inf], got 1"),
        ({"batch_size": {"type": "categorical", "choices": [64, 64]}}, "choices must differ"),
        ({"batch_size": {"type": "categorical", "choices": []}}, "non-empty list"),
        ({"batch_size": {"type": "uniform", "low": 1, "high": 2}}, "type one of"),
        ({"batch_size": {"type": "int", "low": 8, "high": 64, "lg": True}}, "unknown keys"),
        ({"seed": {"type": "int", "low": 0, "high": 1000}}, "seed: high must be an integer in"),
    ],
)  # fmt: skip
def test_a_bad_field_is_named_with_its_allowed_range(spec, message):
    with pytest.raises(ValueError) as exc:
        sp.check_space(PPO, spec)
    assert message in str(exc.value)


def test_choices_of_lists_and_names_reach_the_policy():
    space = sp.check_space(PPO, {
        "policy_kwargs.net_arch": {"type": "categorical", "choices": [[8], {"pi": [4], "vf": [4]}]},
        "policy_kwargs.activation_fn": {"type": "categorical", "choices": ["nn.ReLU"]},
        "n_epochs": {"type": "int", "low": 2, "high": 8, "step": 2},
        "learning_rate": {"type": "float", "low": 1e-5, "high": 1e-3, "log": True},
    })  # fmt: skip
    study = optuna.create_study(sampler=optuna.samplers.RandomSampler(seed=1))
    seen = set()
    for _ in range(12):
        values = sp.suggest(study.ask(), space)
        assert values["n_epochs"] in (2, 4, 6, 8)
        assert math.log10(1e-5) <= math.log10(values["learning_rate"]) <= -3
        entry = sp.apply({"policy_kwargs": "dict(log_std_init=-2.5)", "n_timesteps": 10}, values)
        kwargs = cfg.safe_eval(entry["policy_kwargs"])
        assert kwargs["log_std_init"] == -2.5 and kwargs["net_arch"] == values[
            "policy_kwargs.net_arch"]  # fmt: skip
        assert kwargs["activation_fn"].__name__ == "ReLU"
        seen.add(str(kwargs["net_arch"]))
    assert len(seen) == 2  # both choices, decoded from the JSON text Optuna keeps


def test_apply_keeps_the_seed_out_of_the_entry():
    entry = sp.apply({"n_steps": 8}, {"seed": 3, "n_steps": 16})
    assert entry == {"n_steps": 16}
