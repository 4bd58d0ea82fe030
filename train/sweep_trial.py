"""One trial of a sweep: a ``python -m train.train`` run in its own run folder.

The trial is a subprocess, not a call of ``train.train.main`` in the worker: a crash, a
NaN-driven error or a leak of one trial (torch, the vector env's processes) ends that trial
only, each trial starts from a fresh interpreter (the same as a user's command line, which its
``command.txt`` records), and the worker itself never imports torch. Intermediate values come
from the run's own evaluation log, ``eval/evaluations.npz`` (its evaluations on the fixed
training-distribution episodes of :func:`train.envs.eval_seeds`, never the benchmark suite),
read while the run trains: each new evaluation's mean cost is reported to the trial at its
timestep, and when the pruner says so the run is interrupted (SIGINT: ``train.train`` stops as
on Ctrl-C, keeping its run folder). The objective is ``eval_cost_mean`` of the finished run's
``metrics.json``: the mean cost of its exported policy on those episodes (lower is better).

Beside the trainer's files the run folder holds ``hyperparams.yml`` (the trial's entry, in the
rl-zoo3 format that ``--hyperparams`` reads), ``train.log`` (the run's output) and
``sweep.json`` (the study, trial, state ``complete``/``pruned``/``failed``/``interrupted``,
value and sampled values).
"""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import sys
import time
from typing import Any

import numpy as np
import optuna
import yaml
from optuna.trial import TrialState

from train import sweep_space
from train.runs import RunError, load_evaluations

__all__ = ["ROOT", "train_command", "run_trial"]

ROOT = pathlib.Path(__file__).resolve().parents[1]
POLL_S = 0.5  # seconds between looks at the evaluation log
STOP_TIMEOUT_S = 120.0  # a run that ignores SIGINT this long is killed


def train_command(
    spec: dict[str, Any], run_dir: pathlib.Path, seed: int, vec: str | None
) -> list[str]:
    """The ``train.train`` command line of a trial whose entry is ``run_dir/hyperparams.yml``
    (``vec`` None: the trainer's default vector env)."""
    timesteps = str(spec["timesteps"])
    cmd = [sys.executable, "-m", "train.train", "--algo", spec["algo"], "--env", spec["env_id"],
           "--hyperparams", str(run_dir / "hyperparams.yml"), "--run-dir", str(run_dir),
           "--timesteps", timesteps, "--seed", str(seed), "--eval-freq", str(spec["eval_freq"]),
           "--eval-episodes", str(spec["eval_episodes"]), "--checkpoint-freq", timesteps,
           "--no-progress"]  # fmt: skip
    if vec is not None:
        cmd += ["--vec", vec]
    if spec["env_kwargs"]:
        cmd += ["--env-kwargs", json.dumps(spec["env_kwargs"])]
    return cmd


def _evaluations(log: pathlib.Path) -> list[tuple[int, float]]:
    """(timesteps, mean cost) of each evaluation in the log so far; [] if not readable now."""
    try:
        steps, results, lengths = load_evaluations(log)
    except RunError:  # absent, or being written at this instant
        return []
    costs = -np.mean(results / np.maximum(lengths, 1), axis=1)
    return [(int(s), float(c)) for s, c in zip(steps, costs, strict=True)]


class _Reporter:
    """Reports a run's new evaluations to its trial; remembers when the pruner said stop.

    An evaluation is reported at its multiple of ``every`` (the run evaluates once the timestep
    count reaches one, which with ``n_envs`` envs may be a few steps later), so that the pruner
    compares trials of different ``n_envs`` at the same steps.
    """

    def __init__(self, trial: optuna.Trial, log: pathlib.Path, every: int) -> None:
        self.trial, self.log, self.every, self.last = trial, log, every, -1
        self.pruned_at: int | None = None
        self.mtime = 0.0

    def update(self) -> None:
        try:
            mtime = self.log.stat().st_mtime
        except FileNotFoundError:
            return
        if self.pruned_at is not None or mtime == self.mtime:
            return
        found = _evaluations(self.log)
        if found:
            self.mtime = mtime
        for timesteps, cost in found:
            step = timesteps // self.every * self.every
            if step <= self.last:
                continue
            self.trial.report(cost, step)
            self.last = step
            if self.trial.should_prune():
                self.pruned_at = step
                return


def _stop(child: subprocess.Popen) -> int:
    """SIGINT ``child`` (``train.train`` then ends as on Ctrl-C) and wait; kill if it hangs."""
    if child.poll() is None:
        child.send_signal(signal.SIGINT)
    try:
        return child.wait(STOP_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        child.kill()
        return child.wait()


def _mark(run_dir: pathlib.Path, record: dict[str, Any]) -> None:
    (run_dir / "sweep.json").write_text(json.dumps(record, indent=2) + "\n")


def run_trial(
    study: optuna.Study,
    trial: optuna.Trial,
    spec: dict[str, Any],
    runs_root: pathlib.Path,
    *,
    vec: str | None = None,
    worker: str = "",
) -> dict[str, Any]:
    """Sample ``trial``, train it in ``runs_root/trial_<number>``, tell the study its outcome.

    Returns the record written to the run folder's ``sweep.json``. A KeyboardInterrupt of the
    worker stops the run, tells the trial FAIL (state ``interrupted``) and is re-raised.
    """
    space = {name: sweep_space.Param(**p) for name, p in spec["space"].items()}
    values = sweep_space.suggest(trial, space)
    entry = sweep_space.apply(spec["entry"], values)
    run_dir = (runs_root / f"trial_{trial.number:04d}").absolute()
    record: dict[str, Any] = {"study": study.study_name, "trial": trial.number, "values": values}
    record.update(worker=worker, run_dir=str(run_dir))
    for key in ("values", "worker", "run_dir"):
        trial.set_user_attr(key, record[key])
    if run_dir.exists():
        study.tell(trial, state=TrialState.FAIL)
        raise ValueError(f"{run_dir} exists (another study's trial?): use another --runs-dir")
    run_dir.mkdir(parents=True)
    (run_dir / "hyperparams.yml").write_text(yaml.safe_dump({spec["env_id"]: entry}))
    cmd = train_command(spec, run_dir, int(values.get("seed", spec["seed"])), vec)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT),
               os.environ.get("PYTHONPATH")])))  # fmt: skip
    reporter = _Reporter(trial, run_dir / "eval" / "evaluations.npz", spec["eval_freq"])
    with open(run_dir / "train.log", "w") as log:
        child = subprocess.Popen(cmd, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT, env=env)
        try:
            while child.poll() is None and reporter.pruned_at is None:
                time.sleep(POLL_S)
                reporter.update()
            returncode = _stop(child) if reporter.pruned_at is not None else child.wait()
            reporter.update()  # evaluations written after the last look
        except KeyboardInterrupt:
            record.update(state="interrupted", returncode=_stop(child))
            study.tell(trial, state=TrialState.FAIL)
            _mark(run_dir, record)
            raise
    record["returncode"] = returncode
    metrics_file = run_dir / "metrics.json"
    if reporter.pruned_at is not None:
        record.update(state="pruned", pruned_at=reporter.pruned_at)
        study.tell(trial, state=TrialState.PRUNED)
    elif returncode == 0 and metrics_file.is_file():
        metrics = json.loads(metrics_file.read_text())
        value = float(metrics["eval_cost_mean"])
        record.update(state="complete", value=value, levels=metrics.get("levels"))
        trial.set_user_attr("levels", metrics.get("levels"))
        study.tell(trial, value)
    else:
        lines = (run_dir / "train.log").read_text().strip().splitlines()
        record.update(state="failed", error=lines[-1] if lines else "")
        trial.set_user_attr("error", record["error"][:500])
        study.tell(trial, state=TrialState.FAIL)
    _mark(run_dir, record)
    return record
