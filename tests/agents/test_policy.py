"""The numpy policy schema: the shipped test fixture, round trip, clear errors."""

import json
import pathlib

import numpy as np
import pytest

import agents
from agents.policy import FORMAT, PolicyFileError, load_policy, save_policy
from tests.conftest import make

FIXTURE = pathlib.Path(__file__).resolve().parents[1] / "data" / "tiny_policy.npz"


def test_fixture_policy_computes_its_mlp_by_hand():
    policy = load_policy(FIXTURE)
    obs = np.array([0.2, -0.1, 0.3, 0.5, -0.4])
    with np.load(FIXTURE) as f:
        x = np.clip((obs - f["obs_mean"]) / np.sqrt(f["obs_var"] + f["obs_epsilon"]), -10, 10)
        h = np.tanh(f["w0"] @ x + f["b0"])
        expected = np.clip(f["w1"] @ h + f["b1"], -1, 1)
    np.testing.assert_allclose(policy.predict(obs)[0], expected, rtol=1e-6)
    assert policy.env_id == "macpherson_gym/QuarterCar-v0" and policy.name == "ppo"


def test_fixture_policy_runs_through_make(tmp_path):
    env = make("macpherson_gym/QuarterCar-v0")
    agent = agents.make("ppo", env, path=FIXTURE)
    obs, _ = env.reset(seed=0)
    assert env.action_space.contains(agent.predict(obs)[0])


def test_tanh_squash_scales_to_bounds(tmp_path):
    path = save_policy(tmp_path / "sac.npz", env_id="x", env_kwargs="{}", algo="sac",
                       activation="relu", n_layers=1, w0=np.array([[100.0]]), b0=np.zeros(1),
                       squash="tanh", action_low=np.array([-0.5]), action_high=np.array([1.0]))
    p = load_policy(path)
    assert p.predict(np.array([1.0]))[0][0] == pytest.approx(1.0)
    assert p.predict(np.array([-1.0]))[0][0] == pytest.approx(-0.5)


def test_missing_and_corrupt_files_raise_clearly(tmp_path):
    with pytest.raises(FileNotFoundError, match="no policy file"):
        load_policy(tmp_path / "absent.npz")
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"this is not a zip archive")
    with pytest.raises(PolicyFileError, match="not a readable"):
        load_policy(bad)
    np.savez(tmp_path / "partial.npz", format=np.asarray(FORMAT), n_layers=np.asarray(1))
    with pytest.raises(PolicyFileError, match="missing keys"):
        load_policy(tmp_path / "partial.npz")
    with pytest.raises(PolicyFileError, match="w1"):
        save_policy(tmp_path / "x.npz", env_id="x", env_kwargs="{}", activation="tanh",
                    n_layers=2, w0=np.ones((2, 3)), b0=np.zeros(2), squash="clip",
                    action_low=-np.ones(1), action_high=np.ones(1))


def test_wrong_observation_size_for_env(tmp_path):
    env = make("macpherson_gym/McPherson-v0")  # 6 observations; the fixture takes 5
    with pytest.raises(ValueError, match="observations of size 5"):
        agents.make("ppo", env, path=FIXTURE)


def test_env_options_drop_how_the_policy_was_trained(tmp_path):
    trained = {"preview": 50, "road": {"type": "Mix"}, "speed": [5, 30],
               "reward_weights": {"handling": 8.0}}  # fmt: skip
    path = save_policy(tmp_path / "p.npz", env_id="x", env_kwargs=json.dumps(trained), algo="ppo",
                       activation="tanh", n_layers=1, w0=np.zeros((1, 56)), b0=np.zeros(1),
                       squash="clip", action_low=np.array([-1.0]), action_high=np.array([1.0]))
    p = load_policy(path)
    assert p.env_kwargs == trained
    assert p.env_options == {"preview": 50}
