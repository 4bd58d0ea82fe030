"""train.sweep on one machine: two workers on one journal file share the global budget; a pruned
trial ends cleanly; create checks everything before it writes (PostgreSQL:
test_train_sweep_postgres.py)."""

import json

import pytest
import yaml
from optuna.trial import TrialState

from tests.train import _sweep_tiny as tiny
from train import sweep
from train import sweep_storage as st


@pytest.mark.slow
def test_two_workers_share_a_journal(tmp_path, capsys):
    journal, runs = str(tmp_path / "sweep.log"), tmp_path / "runs"
    tiny.create(tmp_path, journal, 3)
    outs = tiny.workers(journal, runs, 2)
    study, spec = st.load(st.open_storage(journal), "tiny")
    tiny.check_sweep(study, runs, outs, 3)
    assert spec["timesteps"] == 128 and spec["pruner"]["name"] == "median"
    tiny.check_best(capsys, journal, study)
    tiny.workers(journal, runs, 1)  # a worker started after the budget is taken runs nothing
    assert len(st.load(st.open_storage(journal), "tiny")[0].get_trials()) == len(study.trials)


@pytest.mark.slow
def test_a_pruned_trial_ends_cleanly(tmp_path, capsys, one_error):
    journal, runs = str(tmp_path / "sweep.log"), tmp_path / "runs"
    # every cost is above 0 (it is the ratio to the passive car): pruned at the first evaluation
    tiny.create(tmp_path, journal, 1, "--pruner", "threshold", "--threshold", "0")
    sweep.main(["work", "--study", "tiny", "--storage", journal, "--runs-dir", str(runs),
                "--seed", "3"])  # fmt: skip
    out = capsys.readouterr().out
    assert "sampler seed 3" in out and "trial 0: pruned" in out
    study, _ = st.load(st.open_storage(journal), "tiny")
    (trial,) = study.get_trials()
    assert trial.state == TrialState.PRUNED and list(trial.intermediate_values) == [64]
    run = runs / "trial_0000"
    record = json.loads((run / "sweep.json").read_text())
    assert record["state"] == "pruned" and record["pruned_at"] == 64
    assert (run / "config.yml").is_file() and (run / "train.log").is_file()
    assert yaml.safe_load((run / "hyperparams.yml").read_text())[tiny.ENV_ID]["n_envs"] == 1
    line = one_error(lambda: sweep.main(["best", "--study", "tiny", "--storage", journal]))
    assert "no complete trial yet" in line


@pytest.mark.slow
def test_a_failed_trial_is_told_and_marked(tmp_path, capsys):
    journal, runs = str(tmp_path / "sweep.log"), tmp_path / "runs"
    tiny.create(tmp_path, journal, 1)
    study, spec = st.load(st.open_storage(journal), "tiny")
    # settings that train.train refuses (create would have): e.g. written by another version
    study.set_user_attr(st.SPEC_ATTR, {**spec, "entry": {**spec["entry"], "n_stepz": 8}})
    sweep.main(["work", "--study", "tiny", "--storage", journal, "--runs-dir", str(runs)])
    assert "trial 0: failed" in capsys.readouterr().out
    (trial,) = study.get_trials()
    assert trial.state == TrialState.FAIL and "n_stepz" in trial.user_attrs["error"]
    record = json.loads((runs / "trial_0000" / "sweep.json").read_text())
    assert record["state"] == "failed" and record["returncode"] == 2
    assert "n_stepz" in record["error"]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--params", "n_stepz:8"], "unknown PPO hyperparameters"),
        (["--env-kwargs", '{"previwe": 1}'], "unknown env option"),
        (["--env-kwargs", '{"speed": 10.0}'], "RoadDistribution"),
        (["--pruner", "threshold"], "--pruner threshold needs --threshold"),
        (["--space", "absent.yml"], "absent.yml"),
    ],
)
def test_create_checks_everything_before_it_writes(tmp_path, one_error, args, message):
    journal = tmp_path / "sweep.log"
    base = ["create", "--study", "s", "--storage", str(journal), "--algo", "ppo",
            "--env", tiny.ENV_ID, "--params", "n_envs:1"]  # fmt: skip
    if args[0] == "--space":
        args = ["--space", str(tmp_path / args[1])]
    assert message in one_error(lambda: sweep.main([*base, *args]))
    assert not journal.exists()


def test_create_names_the_bad_field_of_a_space(tmp_path, one_error):
    space = tmp_path / "space.yml"
    space.write_text("gae_lambda: {type: float, low: 0.9, high: 1.2}\n")
    args = ["create", "--study", "s", "--storage", str(tmp_path / "j.log"), "--algo", "ppo",
            "--env", tiny.ENV_ID, "--space", str(space)]  # fmt: skip
    line = one_error(lambda: sweep.main(args))
    assert "gae_lambda: high must be a number in [0, 1], got 1.2" in line


def test_work_needs_a_created_study(tmp_path, one_error):
    journal = str(tmp_path / "sweep.log")
    line = one_error(lambda: sweep.main(["work", "--study", "s", "--storage", journal]))
    assert "no journal file" in line and "create first" in line


def test_worker_seeds_differ_by_host_and_process():
    seeds = {sweep.worker_seed(h, p) for h in ("a", "b") for p in (1, 2)}
    assert len(seeds) == 4 and sweep.worker_seed() == sweep.worker_seed()
