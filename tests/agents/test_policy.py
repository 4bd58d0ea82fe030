"""The numpy policy schema: the shipped test fixture, round trip, clear errors."""

import json
import pathlib

import numpy as np
import pytest

from macpherson_gym import agents
from macpherson_gym.agents.policy import FORMAT, PolicyFileError, load_policy, save_policy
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
    path = save_policy(
        tmp_path / "sac.npz",
        env_id="x",
        env_kwargs="{}",
        algo="sac",
        activation="relu",
        n_layers=1,
        w0=np.array([[100.0]]),
        b0=np.zeros(1),
        squash="tanh",
        action_low=np.array([-0.5]),
        action_high=np.array([1.0]),
    )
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
        save_policy(
            tmp_path / "x.npz",
            env_id="x",
            env_kwargs="{}",
            activation="tanh",
            n_layers=2,
            w0=np.ones((2, 3)),
            b0=np.zeros(2),
            squash="clip",
            action_low=-np.ones(1),
            action_high=np.ones(1),
        )


def test_wrong_observation_size_for_env(tmp_path):
    env = make("macpherson_gym/McPherson-v0")  # 6 observations; the fixture takes 5
    with pytest.raises(ValueError, match="observations of size 5"):
        agents.make("ppo", env, path=FIXTURE)


def test_env_options_drop_how_the_policy_was_trained(tmp_path):
    trained = {"preview": 50, "road": {"type": "Mix"}, "speed": [5, 30],
               "reward_weights": {"handling": 8.0}}  # fmt: skip
    path = save_policy(
        tmp_path / "p.npz",
        env_id="x",
        env_kwargs=json.dumps(trained),
        algo="ppo",
        activation="tanh",
        n_layers=1,
        w0=np.zeros((1, 56)),
        b0=np.zeros(1),
        squash="clip",
        action_low=np.array([-1.0]),
        action_high=np.array([1.0]),
    )
    p = load_policy(path)
    assert p.env_kwargs == trained
    assert p.env_options == {"preview": 50}


def _valid_arrays() -> dict:
    return {
        "format": np.asarray(FORMAT), "env_id": np.asarray("macpherson_gym/QuarterCar-v0"),
        "env_kwargs": np.asarray("{}"), "algo": np.asarray("ppo"),
        "activation": np.asarray("tanh"), "n_layers": np.asarray(2),
        "w0": np.ones((3, 5)), "b0": np.zeros(3), "w1": np.ones((1, 3)), "b1": np.zeros(1),
        "squash": np.asarray("clip"), "action_low": -np.ones(1), "action_high": np.ones(1),
        "obs_mean": np.zeros(5), "obs_var": np.ones(5), "obs_epsilon": np.asarray(1e-8),
        "obs_clip": np.asarray(10.0),
    }  # fmt: skip


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"w1": np.array([[1.0, np.nan, 0.0]])}, "w1"),
        ({"b0": np.zeros(4)}, "b0"),
        ({"w1": np.ones((1, 4))}, "w1"),
        ({"action_low": np.array([2.0])}, "action_low"),
        ({"action_high": np.ones(2)}, "action_high"),
        ({"n_layers": np.asarray(10**9)}, "n_layers"),
        ({"n_layers": np.asarray(1.5)}, "n_layers"),
        ({"n_layers": np.asarray(1)}, "w1"),
        ({"payload": np.zeros(1)}, "payload"),
        ({"mean_clip": np.asarray("abc")}, "mean_clip"),
        ({"action_scale": np.asarray(np.inf)}, "action_scale"),
        ({"action_scale": np.asarray(-0.5)}, "action_scale"),
        ({"obs_var": -np.ones(5)}, "obs_var"),
        ({"obs_mean": np.zeros(4)}, "obs_mean"),
        ({"obs_clip": np.asarray([1.0, 2.0])}, "obs_clip"),
        ({"w0": np.ones((3, 5), complex)}, "w0"),
        ({"env_kwargs": np.asarray("[1, 2]")}, "env_kwargs"),
        ({"activation": np.asarray(3)}, "activation"),
    ],
)
def test_inconsistent_or_hostile_files_name_the_field(tmp_path, change, field):
    arrays = _valid_arrays() | change
    np.savez(tmp_path / "p.npz", **arrays)
    with pytest.raises(PolicyFileError, match=field):
        load_policy(tmp_path / "p.npz")
    with pytest.raises(PolicyFileError, match=field):
        save_policy(tmp_path / "q.npz", **arrays)
    assert not (tmp_path / "q.npz").exists()


def test_partial_normalisation_is_refused(tmp_path):
    arrays = _valid_arrays()
    del arrays["obs_clip"]
    np.savez(tmp_path / "p.npz", **arrays)
    with pytest.raises(PolicyFileError, match="obs_clip"):
        load_policy(tmp_path / "p.npz")


def test_a_compressed_bomb_is_refused_before_it_is_allocated(tmp_path):
    """A 40 MB member that compresses to ~40 kB: refused from its header, nothing allocated."""
    import tracemalloc
    import zipfile

    path = tmp_path / "bomb.npz"
    header = {"descr": "<f8", "fortran_order": False, "shape": (5, 10**6)}
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as z:
        for key, value in _valid_arrays().items():
            if key == "w0":
                with z.open("w0.npy", "w", force_zip64=True) as fp:
                    np.lib.format.write_array_header_1_0(fp, header)
                    chunk = bytes(2**20)
                    for _ in range(40):
                        fp.write(chunk)
            else:
                with z.open(f"{key}.npy", "w") as fp:
                    np.lib.format.write_array(fp, np.asarray(value))
    assert path.stat().st_size < 200_000
    tracemalloc.start()
    with pytest.raises(PolicyFileError, match="w0 declares 40000000 bytes"):
        load_policy(path)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 4 * 2**20


def test_a_member_that_lies_about_its_shape_is_refused(tmp_path):
    """A header declaring 8 GB over a few bytes of data: refused before any allocation."""
    import zipfile

    path = tmp_path / "liar.npz"
    with zipfile.ZipFile(path, "w") as z:
        for key, value in _valid_arrays().items():
            with z.open(f"{key}.npy", "w") as fp:
                if key == "b0":
                    header = {"descr": "<f8", "fortran_order": False, "shape": (10**9,)}
                    np.lib.format.write_array_header_1_0(fp, header)
                    fp.write(bytes(24))
                else:
                    np.lib.format.write_array(fp, np.asarray(value))
    with pytest.raises(PolicyFileError, match="b0 declares"):
        load_policy(path)


def test_the_valid_fixture_of_these_tests_loads(tmp_path):
    np.savez(tmp_path / "p.npz", **_valid_arrays())
    assert load_policy(tmp_path / "p.npz").obs_dim == 5


def _arrays(obs_dim, **extra):
    rng = np.random.default_rng(4)
    return dict(env_id="x", env_kwargs="{}", algo="ppo", activation="tanh", n_layers=2,
                w0=rng.normal(size=(8, obs_dim)), b0=rng.normal(size=8), w1=np.zeros((1, 8)),
                b1=np.zeros(1), squash="clip", action_low=-np.ones(1), action_high=np.ones(1),
                obs_mean=rng.normal(size=obs_dim), obs_var=rng.uniform(0.5, 2.0, obs_dim),
                obs_epsilon=np.asarray(1e-8), obs_clip=np.asarray(10.0), **extra)  # fmt: skip


@pytest.mark.parametrize(("env_id", "baseline"), [("macpherson_gym/McPherson-v1", "lqr"),
                         ("macpherson_gym/McPhersonPreview-v1", "lqr_preview")])  # fmt: skip
def test_residual_with_a_zero_last_layer_acts_as_its_baseline(tmp_path, env_id, baseline):
    from macpherson_gym.agents.lqr import baseline_gain

    env = make(env_id)
    dim = env.observation_space.shape[0]
    gain = baseline_gain(env, baseline)
    path = save_policy(tmp_path / "r.npz", **_arrays(dim, baseline_gain=gain,
                       residual_scale=np.asarray(0.5), baseline=baseline))  # fmt: skip
    obs = np.random.default_rng(5).normal(0.0, 1.0, (64, dim)).astype(np.float32)
    policy, agent = load_policy(path), agents.make(baseline, env)
    expected = np.clip(agent.act(obs.astype(float)), -1.0, 1.0)  # the law, to rounding
    np.testing.assert_allclose(policy.act(obs.astype(float)), expected, rtol=0, atol=1e-12)
    assert np.mean(np.abs(expected) == 1.0) > 0.05  # the clip is exercised


def test_residual_and_linear_path_add_to_the_mlp(tmp_path):
    rng = np.random.default_rng(6)
    gain, lin = rng.normal(size=(1, 3)), rng.normal(size=(1, 3))
    arrays = _arrays(3, baseline_gain=gain, residual_scale=np.asarray(0.25), linear_w=lin)
    arrays["w1"] = rng.normal(size=(1, 8)) * 0.3
    p = load_policy(save_policy(tmp_path / "p.npz", **arrays))
    obs = rng.normal(size=(50, 3)) * 0.3
    x = np.clip((obs - arrays["obs_mean"]) / np.sqrt(arrays["obs_var"] + 1e-8), -10, 10)
    y = np.tanh(x @ arrays["w0"].T + arrays["b0"]) @ arrays["w1"].T + x @ lin.T
    expected = np.clip(obs @ gain.T + 0.25 * np.clip(y, -1, 1), -1, 1)
    np.testing.assert_allclose(p.act(obs), expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("key", ["baseline_gain", "linear_w"])
def test_path_matrices_must_fit_the_policy(tmp_path, key):
    extra = {key: np.zeros((1, 4)), **({"residual_scale": 1.0} if key == "baseline_gain" else {})}
    with pytest.raises(PolicyFileError, match=rf"{key} must have shape \(1, 3\)"):
        save_policy(tmp_path / "p.npz", **_arrays(3, **extra))
    with pytest.raises(PolicyFileError, match="baseline_gain and residual_scale go together"):
        save_policy(tmp_path / "p.npz", **_arrays(3, residual_scale=np.asarray(1.0)))
    with pytest.raises(PolicyFileError, match="residual_scale must be > 0"):
        save_policy(tmp_path / "p.npz", **_arrays(3, baseline_gain=np.zeros((1, 3)),
                                                  residual_scale=np.asarray(-1.0)))  # fmt: skip
