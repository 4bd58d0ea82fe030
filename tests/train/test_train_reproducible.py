"""Training with the same seed gives the same policy; another seed gives another."""

import numpy as np
import pytest

from train.train import main

ARGS = {
    "ppo": "--timesteps 256 --params n_steps:64 batch_size:64 policy_kwargs:dict(net_arch=[8])",
    "sac": "--timesteps 200 --params learning_starts:50 policy_kwargs:dict(net_arch=[8])",
}
COMMON = "--n-envs 2 --eval-episodes 1 --no-progress --env-kwargs".split() + ['{"duration_s": 0.5}']


def _train(run, algo, *extra: str, params: str = "") -> dict[str, np.ndarray]:
    args = (ARGS[algo] + params).split()
    main(["--algo", algo, "--run-dir", str(run), *args, *COMMON, *extra])
    with np.load(run / "policy.npz") as f:
        return {k: f[k] for k in f.files if k[0] in "wb" or k.startswith("obs_")}


def _assert_same(first: dict, again: dict) -> None:
    assert first.keys() == again.keys()
    for key in first:
        np.testing.assert_array_equal(first[key], again[key], err_msg=key)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_same_seed_same_weights(tmp_path, algo):
    env = ["--env", "macpherson_gym/QuarterCar-v0", "--eval-freq", "0"]
    first, again, other = (_train(tmp_path / n, algo, *env, "--seed", s) for n, s in
                           (("a", "0"), ("b", "0"), ("c", "1")))  # fmt: skip
    _assert_same(first, again)
    assert any(not np.array_equal(first[k], other[k]) for k in first)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_native_vector_env_trains_as_dummy(tmp_path, algo):
    """The shipped hyperparameters' env_wrapper (road distribution, passive-relative reward,
    SAC's action scale) run as env options in the batched env: the same weights as dummy."""
    pytest.importorskip("macpherson_gym.vector.sb3")
    env = ["--env", "macpherson_gym/McPherson-v0", "--eval-freq", "128"]
    dummy, native = (_train(tmp_path / v, algo, *env, "--vec", v) for v in ("dummy", "native"))
    _assert_same(dummy, native)
