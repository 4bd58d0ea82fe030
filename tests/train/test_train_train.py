"""train.train never leaves a run folder at a dead end: validation first, resumable interrupts,
broken checkpoints skipped, seeds independent of failed attempts, one-line errors."""

import json
import pathlib

import numpy as np
import pytest
import yaml

from train import callbacks as cb
from train import export
from train.train import main

PPO_TINY = ["--algo", "ppo", "--env", "macpherson_gym/QuarterCar-v0", "--no-progress",
            "--params", "n_steps:64", "batch_size:64", "policy_kwargs:dict(net_arch=[8])",
            "--n-envs", "1", "--eval-episodes", "1", "--eval-freq", "64"]  # fmt: skip
SHORT = ["--env-kwargs", '{"duration_s": 0.5}']


def _weights(run: pathlib.Path) -> dict[str, np.ndarray]:
    with np.load(run / "policy.npz") as f:
        return {k: f[k] for k in f.files if k[0] in "wb" or k.startswith("obs_")}


def _assert_same(a: pathlib.Path, b: pathlib.Path) -> None:
    first, again = _weights(a), _weights(b)
    assert first.keys() == again.keys()
    for key in first:
        np.testing.assert_array_equal(first[key], again[key], err_msg=key)
    for run in (a, b):
        with np.load(run / "eval" / "evaluations.npz") as f:
            assert list(f["timesteps"]) == list(range(64, json.loads(
                (run / "metrics.json").read_text())["timesteps"] + 1, 64))  # fmt: skip


def _interrupted(monkeypatch, at: int, argv: list[str]) -> None:
    """Run ``main(argv)`` with a Ctrl-C once ``at`` timesteps are reached."""
    original = cb.ResumableCheckpoint._on_step

    def on_step(self):
        if self.num_timesteps >= at:
            raise KeyboardInterrupt
        return original(self)

    with monkeypatch.context() as m:
        m.setattr(cb.ResumableCheckpoint, "_on_step", on_step)
        with pytest.raises(SystemExit) as exc:
            main(argv)
    assert exc.value.code == 130


@pytest.mark.slow
def test_interrupts_and_failed_attempts_change_nothing(tmp_path, monkeypatch, capsys, copy_run):
    fresh, cut = tmp_path / "fresh", tmp_path / "cut"
    once = [*PPO_TINY, "--timesteps", "100", "--checkpoint-freq", "1000", *SHORT]
    main([*once, "--run-dir", str(fresh)])
    out = capsys.readouterr().out
    assert out.count(f"run folder: {fresh}") == 2  # at the start and at the end
    assert "the budget of 100 timesteps trains to 128" in out
    # Ctrl-C after an evaluation, before the first checkpoint: --resume starts over
    _interrupted(monkeypatch, 100, [*once, "--run-dir", str(cut)])
    assert f"--resume {cut}" in capsys.readouterr().err
    main(["--resume", str(cut), "--no-progress"])
    assert "from the start" in capsys.readouterr().out
    _assert_same(fresh, cut)
    # a resume that fails before its first checkpoint does not shift the next one's seeds
    straight = copy_run(fresh, "straight")
    main(["--resume", str(straight), "--timesteps", "256", "--no-progress"])
    _interrupted(monkeypatch, 200, ["--resume", str(fresh), "--timesteps", "256", "--no-progress"])
    main(["--resume", str(fresh), "--timesteps", "256", "--no-progress"])
    _assert_same(fresh, straight)
    assert json.loads((fresh / "segments.json").read_text()) == [0, 128]
    assert sorted(p.name for p in (fresh / "monitor").iterdir()) == [
        "train_0.monitor.csv", "train_1.monitor.csv"]  # fmt: skip


def test_resume_skips_a_broken_newest_checkpoint(tiny_runs, capsys, copy_run):
    run = copy_run(tiny_runs["ppo"], "run")
    newest = run / "checkpoints" / "rl_model_128_steps.zip"
    newest.write_bytes(newest.read_bytes()[:-200])
    metrics = main(["--resume", str(run), "--timesteps", "192", "--no-progress"])
    captured = capsys.readouterr()
    assert f"skipping checkpoint {newest}" in captured.err
    assert "rl_model_64_steps.zip (64 timesteps)" in captured.out
    assert metrics["timesteps"] == 192 and metrics["trained_this_session"] == 128


def test_a_changed_env_on_resume_is_one_error(tiny_runs, copy_run, one_error):
    run = copy_run(tiny_runs["ppo"], "run")
    config = yaml.safe_load((run / "config.yml").read_text())
    config["env_kwargs"]["preview"] = 2  # two more observations than it was trained on
    (run / "config.yml").write_text(yaml.safe_dump(config))
    commands = (run / "command.txt").read_text()
    line = one_error(lambda: main(["--resume", str(run), "--no-progress"]))
    assert "the env no longer matches" in line
    assert (run / "command.txt").read_text() == commands  # the failed attempt left no trace
    assert sorted(p.name for p in (run / "monitor").iterdir()) == ["train_0.monitor.csv"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--params", "env_wrapper:[{'macpherson_gym.wrappers.PassiveRelativeReward': "
          "{'min_cost': -1}}]"], "min_cost"),
        (["--params", "env_wrapper:[{'macpherson_gym.wrappers.RoadDistribution': "
          "{'rode': 1}}]"], "rode"),
        (["--params", "n_steps:1"], "n_steps"),
        (["--env-kwargs", '{"speed": 10.0}'], "RoadDistribution"),
        (["--env-kwargs", '{"action_scale": 0.5}'], "ActionScale env_wrapper"),
        (["--env-kwargs", "[1, 2]"], "must be a JSON object"),
        (["--env-kwargs", "{"], "not valid JSON"),
    ],
)  # fmt: skip
def test_nothing_is_written_before_everything_is_checked(tmp_path, one_error, args, message):
    run = tmp_path / "run"
    base = [*PPO_TINY, "--timesteps", "64", *SHORT]
    assert message in one_error(lambda: main([*base, "--run-dir", str(run), *args]))
    assert not run.exists()


def test_export_best_without_evaluations_says_how(tiny_runs, copy_run, one_error):
    run = copy_run(tiny_runs["ppo"], "run")
    for path in (run / "eval").iterdir():
        path.unlink()
    line = one_error(lambda: export.main([str(run), "--best"]))
    assert "--eval-freq" in line and "without --best" in line
