"""The SB3 adapter: DummyVecEnv's semantics bit for bit, SB3's VecEnv checks, PPO trains on it."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.utils import check_for_correct_spaces  # noqa: E402
from stable_baselines3.common.vec_env import (  # noqa: E402
    DummyVecEnv,
    VecCheckNan,
    VecMonitor,
    VecNormalize,
)

from macpherson_gym.envs.vector_starts import THREADED_STARTS_MIN  # noqa: E402
from macpherson_gym.vector.sb3 import SB3VecEnv, make_vec_env  # noqa: E402

KWARGS = {"duration_s": 0.15}  # short episodes: same-step resets every 15 steps


def test_steps_equal_dummy_vec_env_bit_for_bit(env_id):
    n = 4
    native = make_vec_env(env_id, n, **KWARGS)
    dummy = DummyVecEnv([lambda: gym.make(env_id, **KWARGS) for _ in range(n)])
    native.seed(9), dummy.seed(9)
    assert native.reset().tobytes() == dummy.reset().tobytes()
    rng = np.random.default_rng(2)
    ends = 0
    for t in range(50):
        actions = rng.uniform(-1, 1, size=(n, 1)).astype(np.float32)
        (obs, rew, done, infos), (obs_d, rew_d, done_d, infos_d) = (
            native.step(actions),
            dummy.step(actions),
        )
        assert obs.tobytes() == obs_d.tobytes() and rew.tobytes() == rew_d.tobytes(), t
        assert done.tobytes() == done_d.tobytes(), t
        for info, info_d in zip(infos, infos_d, strict=True):
            assert info["TimeLimit.truncated"] == info_d["TimeLimit.truncated"]
            assert ("terminal_observation" in info) == ("terminal_observation" in info_d)
            if "terminal_observation" in info:
                assert (
                    info["terminal_observation"].tobytes()
                    == info_d["terminal_observation"].tobytes()
                )
                ends += 1
    assert ends >= n


def test_passes_sb3_vec_env_checks(env_id):
    venv = make_vec_env(env_id, 3, **KWARGS)
    single = gym.make(env_id)
    check_for_correct_spaces(venv, single.observation_space, single.action_space)
    assert venv.get_attr("render_mode") == [None] * 3
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * 3
    assert len(venv.env_method("linear_model", indices=[0])) == 1
    checked = VecNormalize(VecMonitor(VecCheckNan(venv, raise_exception=True)))
    obs = checked.reset()
    assert obs.shape == (3, single.observation_space.shape[0])
    episodes = 0
    for _ in range(40):
        obs, rewards, dones, infos = checked.step(
            np.stack([venv.action_space.sample() for _ in range(3)])
        )
        assert np.all(np.isfinite(obs)) and rewards.dtype == np.float32
        episodes += sum("episode" in info for info in infos)  # VecMonitor's episode records
    assert episodes >= 3
    with pytest.raises(ValueError, match="SuspensionVectorEnv"):
        SB3VecEnv(single)


def test_ppo_trains_a_few_hundred_steps(env_id):
    venv = VecMonitor(make_vec_env(env_id, 4, **KWARGS))
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=512)
    assert model.num_timesteps >= 512 and len(model.ep_info_buffer) > 0
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (4, 1)


def test_copies_continue_identically(env_id):
    """deepcopy and pickle of a running adapter whose vector env's threads have started
    (N >= THREADED_STARTS_MIN): both copies continue as the original does, bit for bit."""
    n = THREADED_STARTS_MIN + 2
    venv = make_vec_env(env_id, n, **KWARGS)
    venv.seed(3)
    venv.reset()
    rng = np.random.default_rng(4)
    for _ in range(17):  # past the first same-step reset of all N envs (on threads)
        venv.step(rng.uniform(-1, 1, size=(n, 1)).astype(np.float32))
    assert venv.venv.starts.threads_started
    copies = [copy.deepcopy(venv), pickle.loads(pickle.dumps(venv))]
    for t in range(35):  # across two more resets
        actions = rng.uniform(-1, 1, size=(n, 1)).astype(np.float32)
        obs, rewards, dones, infos = venv.step(actions)
        for k, twin in enumerate(copies):
            obs_c, rewards_c, dones_c, infos_c = twin.step(actions)
            assert obs_c.tobytes() == obs.tobytes() and rewards_c.tobytes() == rewards.tobytes()
            assert dones_c.tobytes() == dones.tobytes(), (k, t)
            assert [sorted(i) for i in infos_c] == [sorted(i) for i in infos], (k, t)
            for info, info_c in zip(infos, infos_c, strict=True):
                assert info["TimeLimit.truncated"] == info_c["TimeLimit.truncated"]
                if "terminal_observation" in info:
                    assert (
                        info["terminal_observation"].tobytes()
                        == info_c["terminal_observation"].tobytes()
                    )
