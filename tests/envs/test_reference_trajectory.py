"""Stored reference rollouts guard against silent drift of dynamics, reward or observation.

Any change that alters them must bump the env version (CHANGELOG.md) and refresh the files:
``python -m tests.envs.test_reference_trajectory`` (which writes the missing ones of new ids and
refuses to overwrite a stored one unless given ``--overwrite``).
"""

import pathlib

import gymnasium as gym
import numpy as np
import pytest

from macpherson_gym.versions import ENV_IDS

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"
N_STEPS = 300


def _file(env_id):
    return DATA / (env_id.split("/")[1].replace("-", "_").lower() + "_reference.npz")


def _record(env_id):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=2026)
    actions = 0.8 * np.sin(0.05 * np.arange(N_STEPS))[:, None].astype(np.float32)
    observations, rewards = [obs], []
    for a in actions:
        obs, r, *_ = env.step(a)
        observations.append(obs)
        rewards.append(r)
    return {"obs": np.array(observations), "reward": np.array(rewards), "action": actions}


@pytest.mark.parametrize("env_id", list(ENV_IDS))
def test_rollout_matches_stored_reference(env_id):
    path = _file(env_id)
    if not path.exists():
        pytest.fail(
            f"no reference stored for {env_id}: run python -m tests.envs.test_reference_trajectory"
        )
    ref = np.load(path)
    got = _record(env_id)
    # not bit for bit: the files come from one machine, and the ISO road's FFT and the kernels'
    # libm (sin, cos, atan2) differ by ulps elsewhere, which moves the float64 rewards by ~1e-13
    # relative (measured with 1-100 ulp road perturbations); the observations are float32, so
    # rtol 1e-6 is ~8 float32 ulps, and rtol 1e-9 on the rewards still catches any real drift
    np.testing.assert_allclose(got["obs"], ref["obs"], rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(got["reward"], ref["reward"], rtol=1e-9, atol=1e-12)


if __name__ == "__main__":
    import sys

    import macpherson_gym  # noqa: F401  (registers the envs)

    DATA.mkdir(exist_ok=True)
    for env_id in ENV_IDS:
        if _file(env_id).exists() and "--overwrite" not in sys.argv:
            continue
        np.savez(_file(env_id), **_record(env_id))
        print("wrote", _file(env_id))
