"""Run folders are data: curves, export and resume run no code from one, and say one error."""

import base64
import json
import os
import pathlib
import pickle
import subprocess
import sys
import zipfile

import numpy as np
import pytest
import yaml
from stable_baselines3 import PPO, SAC

from train import curves, export, runs
from train import train as train_cli
from train.envs import run_wrappers

ROOT = pathlib.Path(__file__).resolve().parents[2]
PAYLOAD = "import pathlib\npathlib.Path({marker!r}).write_text('ran')\n"


class _Payload:
    """Unpickling this creates the marker file (``open(marker, "w")``)."""

    def __init__(self, marker: pathlib.Path) -> None:
        self.marker = str(marker)

    def __reduce__(self):
        return open, (self.marker, "w")


def _attempts(run: pathlib.Path, out: pathlib.Path) -> dict:
    return {
        "curves": lambda: curves.main([str(run), "--out", str(out)]),
        "export": lambda: export.main([str(run), "--out", str(out / "p.npz")]),
        "resume": lambda: train_cli.main(["--resume", str(run), "--no-progress"]),
    }


def test_env_ids_of_other_modules_are_refused(
    tiny_runs, tmp_path, monkeypatch, copy_run, one_error
):
    # as `python -m` from tmp_path: its folders are importable
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    run = copy_run(tiny_runs["ppo"], "runs/evil")
    marker = tmp_path / "marker"
    (run / "payload.py").write_text(PAYLOAD.format(marker=str(marker)))
    config = yaml.safe_load((run / "config.yml").read_text())
    config["env_id"] = "runs.evil.payload:macpherson_gym/QuarterCar-v0"
    (run / "config.yml").write_text(yaml.safe_dump(config))
    for name, attempt in _attempts(run, tmp_path / "out").items():
        assert "is not a registered" in one_error(attempt), name
        assert not marker.exists(), name
    res = subprocess.run(  # the real `python -m train.curves` too
        [sys.executable, "-m", "train.curves", "runs/evil", "--out", "out"], cwd=tmp_path,
        capture_output=True, text=True, env={**os.environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip
    assert res.returncode == 2 and res.stderr.startswith("error: ") and not marker.exists()
    assert len(res.stderr.splitlines()) == 1, res.stderr
    assert runs.check_env_id("macpherson_gym:macpherson_gym/QuarterCar-v0") == config[
        "env_id"].split(":")[1]  # fmt: skip


def test_yaml_python_tags_are_refused(tiny_runs, tmp_path, copy_run, one_error):
    run = copy_run(tiny_runs["ppo"], "run")
    marker = tmp_path / "marker"
    text = (run / "config.yml").read_text()
    (run / "config.yml").write_text(
        text + f"evil: !!python/object/apply:os.system ['touch {marker}']\n"
    )
    for name, attempt in _attempts(run, tmp_path / "out").items():
        assert "not plain YAML data" in one_error(attempt), name
        assert not marker.exists(), name
    hyperparams = tmp_path / "evil.yml"
    hyperparams.write_text(f"macpherson_gym/QuarterCar-v0: !!python/object/apply:os.system "
                           f"['touch {marker}']\n")  # fmt: skip
    line = one_error(lambda: train_cli.main(
        ["--algo", "ppo", "--env", "macpherson_gym/QuarterCar-v0", "--hyperparams",
         str(hyperparams), "--run-dir", str(tmp_path / "new")]))  # fmt: skip
    assert "not plain YAML data" in line and not marker.exists()


def _plant_pickles(run: pathlib.Path, marker: pathlib.Path) -> None:
    """Every VecNormalize pickle, and the cloudpickled entries of every model zip's data,
    become payloads (the weights and the .npz statistics stay intact)."""
    payload = pickle.dumps(_Payload(marker), protocol=2)
    for pkl in run.rglob("*vecnormalize*.pkl"):
        pkl.write_bytes(payload)
    for path in run.rglob("*.zip"):
        with zipfile.ZipFile(path) as z:
            members = {name: z.read(name) for name in z.namelist()}
        data = json.loads(members["data"])
        for value in data.values():
            if isinstance(value, dict) and ":serialized:" in value:
                value[":serialized:"] = base64.b64encode(payload).decode()
        members["data"] = json.dumps(data).encode()
        with zipfile.ZipFile(path, "w") as z:
            for name, raw in members.items():
                z.writestr(name, raw)


def test_pickles_in_a_run_folder_never_run(tiny_runs, tmp_path, copy_run, one_error):
    run = copy_run(tiny_runs["sac"], "run")
    marker = tmp_path / "marker"
    _plant_pickles(run, marker)
    for best in ([], ["--best"]):
        assert export.main([str(run), "--out", str(tmp_path / "p.npz"), *best]) == 0
    curves.main([str(run), "--out", str(tmp_path / "curves")])
    assert not marker.exists()
    with zipfile.ZipFile(run / "model.zip") as z:  # now the weights themselves
        members = {name: z.read(name) for name in z.namelist()}
    members["policy.pth"] = pickle.dumps(_Payload(marker), protocol=2)
    with zipfile.ZipFile(run / "model.zip", "w") as z:
        for name, raw in members.items():
            z.writestr(name, raw)
    assert "not a plain state dict" in one_error(lambda: export.main([str(run)]))
    assert not marker.exists()


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_export_reads_what_sb3_would_load(tiny_runs, tmp_path, algo):
    """The data-only export equals the former one (SB3's load and the unpickled statistics)."""
    run = tiny_runs[algo]
    config, command = runs.read_run(run)
    pickles = list(run.rglob("*vecnormalize*.pkl"))
    assert len(pickles) == 4  # final, best and two checkpoints: each has its plain-arrays twin
    for pkl in pickles:
        stats = runs.read_normalization(pkl.with_suffix(".npz"))
        assert list(stats["obs_mean"].shape) == config["spaces"]["observation"]["shape"]
    for model, stats in (("model.zip", "vecnormalize.pkl"),
                         ("eval/best_model.zip", "eval/best_vecnormalize.pkl")):  # fmt: skip
        sb3_model = {"ppo": PPO, "sac": SAC}[algo].load(run / model, device="cpu")
        with open(run / stats, "rb") as f:
            vec_normalize = pickle.load(f)
        before = export.export_policy(
            sb3_model, vec_normalize, tmp_path / "before.npz", env_id=config["env_id"],
            env_kwargs=config["env_kwargs"], command=command,
            action_scale=export.action_scale_of(run_wrappers(config)),
        )  # fmt: skip
        after = export.export_run(run / model, tmp_path / "after.npz")
        with np.load(before) as a, np.load(after) as b:
            assert a.files == b.files
            for key in a.files:
                assert a[key].dtype == b[key].dtype, key
                np.testing.assert_array_equal(a[key], b[key], err_msg=key)
        assert before.read_bytes() == after.read_bytes()


def test_truncated_evaluation_log_is_one_error(tiny_runs, tmp_path, copy_run, one_error):
    run = copy_run(tiny_runs["ppo"], "run")
    log = run / "eval" / "evaluations.npz"
    log.write_bytes(log.read_bytes()[:100])
    out = tmp_path / "out"
    assert "not a readable evaluation log" in one_error(_attempts(run, out)["curves"])
    assert "not a readable evaluation log" in one_error(_attempts(run, out)["resume"])


def test_the_recorded_env_config_must_be_valid_and_what_the_kwargs_make_today(tmp_path):
    import gymnasium as gym

    from macpherson_gym.envs.config import EnvConfig

    env_config = gym.make("macpherson_gym/QuarterCar-v0", dt=0.02).unwrapped.config.to_dict()
    config = {"env_config": env_config}
    runs.check_env_config(config, env_config, tmp_path)  # the same env: fine
    runs.check_env_config({}, env_config, tmp_path)  # runs from before env_config: fine
    assert EnvConfig.from_dict(env_config).dt == 0.02  # the run folder rebuilds its env
    changed = dict(env_config, dt=0.01)
    with pytest.raises(runs.RunError, match=r"differs from the recorded env_config in \['dt'\]"):
        runs.check_env_config(config, changed, tmp_path)
    broken = {"env_config": dict(env_config, version=99)}
    with pytest.raises(runs.RunError, match="not a valid env config"):
        runs.check_env_config(broken, env_config, tmp_path)
