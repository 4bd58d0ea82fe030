"""train.residual: a residual run acts as its wrapper in every vector env, and exports."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv

import macpherson_gym  # noqa: F401
from macpherson_gym.agents.lqr import baseline_gain
from macpherson_gym.agents.policy import load_policy
from macpherson_gym.agents.residual import ResidualAction
from macpherson_gym.wrappers import ActionScale, PassiveRelativeReward
from train import residual
from train.config import HYPERPARAMS_DIR
from train.train import main

PREVIEW = "macpherson_gym/McPhersonPreview-v1"
RESIDUAL = (ResidualAction, {"baseline": "lqr_preview", "scale": 0.5})


def test_residual_wrapper_must_be_last_once_and_alone():
    assert residual.residual_wrapper([(PassiveRelativeReward, {})]) is None
    assert residual.residual_wrapper([(PassiveRelativeReward, {}), RESIDUAL]) == RESIDUAL[1]
    for bad in ([RESIDUAL, (PassiveRelativeReward, {})], [RESIDUAL, RESIDUAL]):
        with pytest.raises(ValueError, match="must be the last wrapper"):
            residual.residual_wrapper(bad)
    with pytest.raises(ValueError, match="own scale"):
        residual.residual_wrapper([(ActionScale, {"scale": 0.5}), RESIDUAL])
    assert residual.inner_wrappers([(PassiveRelativeReward, {}), RESIDUAL]) == [
        (PassiveRelativeReward, {})
    ]


def test_vector_residual_is_the_wrapper_bit_for_bit():
    """Around a vector env (autoresets included), the same actions as the per-env wrapper."""
    kwargs = {"duration_s": 0.3}
    per_env = DummyVecEnv([lambda: ResidualAction(gym.make(PREVIEW, **kwargs), **RESIDUAL[1])] * 2)
    plain = DummyVecEnv([lambda: gym.make(PREVIEW, **kwargs)] * 2)
    vec = residual.wrap_vec(plain, PREVIEW, kwargs, [RESIDUAL])
    assert isinstance(vec, residual.VecResidualAction)
    for v in (per_env, vec):
        v.seed(5)
    obs_a, obs_b = per_env.reset(), vec.reset()
    rng = np.random.default_rng(0)
    for _ in range(70):  # past the end of the 30-step episodes
        actions = rng.uniform(-0.3, 0.3, (2, 1)).astype(np.float32)
        (obs_a, r_a, d_a, _), (obs_b, r_b, d_b, _) = (v.step(actions) for v in (per_env, vec))
        assert np.array_equal(obs_a, obs_b) and np.array_equal(r_a, r_b)
        assert np.array_equal(d_a, d_b)


def test_residual_arrays_hold_the_baselines_gain():
    arrays = residual.residual_arrays(PREVIEW, {}, [RESIDUAL])
    assert np.array_equal(arrays["baseline_gain"], baseline_gain(gym.make(PREVIEW), "lqr_preview"))
    assert float(arrays["residual_scale"]) == 0.5 and str(arrays["baseline"]) == "lqr_preview"
    assert residual.residual_arrays(PREVIEW, {}, []) == {}


def _train(run, vec):
    main(["--algo", "ppo", "--env", PREVIEW, "--run-dir", str(run), "--timesteps", "128",
          "--hyperparams", str(HYPERPARAMS_DIR / "ppo_residual.yml"), "--n-envs", "2",
          "--params", "n_steps:64", "batch_size:64", "policy_kwargs:dict(net_arch=[8])",
          "--eval-freq", "64", "--eval-episodes", "1", "--no-progress", "--vec", vec,
          "--env-kwargs", '{"duration_s": 0.5}'])  # fmt: skip
    with np.load(run / "policy.npz") as f:
        return {k: f[k] for k in f.files if k != "command"}


@pytest.mark.slow
def test_residual_run_trains_alike_in_native_and_dummy_and_exports(tmp_path):
    """The export itself checks the env's actions (baseline + SB3's) to 1e-5."""
    pytest.importorskip("macpherson_gym.vector.sb3")
    dummy, native = (_train(tmp_path / v, v) for v in ("dummy", "native"))
    assert dummy.keys() == native.keys() and "baseline_gain" in dummy
    for key in dummy:
        np.testing.assert_array_equal(dummy[key], native[key], err_msg=key)
    policy = load_policy(tmp_path / "native" / "policy.npz")
    assert policy.residual is not None and policy.residual[1] == 1.0
