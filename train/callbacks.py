"""Callbacks: evaluation on fixed episodes (resumable logs) and checkpoints that resume.

Files of a run folder written here (``eval/`` and ``checkpoints/``):

- ``eval/evaluations.npz``: SB3's evaluation log (``timesteps``, ``results`` = episode returns
  and ``ep_lengths``, one row per evaluation); cost = ``-results / ep_lengths``.
- ``eval/best_model.zip`` and ``eval/best_vecnormalize.pkl``: the best evaluated policy.
- ``checkpoints/rl_model_<n>_steps.zip`` (+ ``rl_model_vecnormalize_<n>_steps.pkl`` and, for
  off-policy algorithms, the newest ``rl_model_replay_buffer_<n>_steps.pkl`` only).

Beside every VecNormalize ``.pkl`` (which only ``--resume`` unpickles) the same statistics are
written as plain arrays, ``.npz`` of the same name (:func:`save_vecnormalize`), for
:mod:`train.export`.
"""

from __future__ import annotations

import pathlib
import re
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecEnv

from train.runs import RunError, load_evaluations, save_normalization

__all__ = [
    "FixedEpisodesEval",
    "SaveVecNormalize",
    "save_vecnormalize",
    "ResumableCheckpoint",
    "checkpoints",
    "companions",
]

CHECKPOINT = re.compile(r"rl_model_(\d+)_steps\.zip$")


def save_vecnormalize(vec_normalize: Any, path: pathlib.Path) -> None:
    """Save VecNormalize to ``path`` (a pickle, for resuming) and its observation statistics
    beside it as plain arrays (``path`` with suffix ``.npz``, for export)."""
    vec_normalize.save(str(path))
    save_normalization(vec_normalize, path.with_suffix(".npz"))


class SaveVecNormalize(BaseCallback):
    """Save the training env's VecNormalize statistics to ``path`` (on each new best model)."""

    def __init__(self, path: pathlib.Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        vec_normalize = self.model.get_vec_normalize_env()
        if vec_normalize is not None:
            save_vecnormalize(vec_normalize, self.path)
        return True


class FixedEpisodesEval(EvalCallback):
    """EvalCallback that plays the same episodes at every evaluation and resumes its log.

    The evaluation env must come from :func:`train.envs.make_eval_env` (its seeds are rewound
    before each evaluation). It evaluates whenever the timestep count reaches a multiple of
    ``eval_freq`` (all envs together; 0: never), so resumed runs and runs of other seeds are
    evaluated at the same timesteps. A session that starts at ``start`` timesteps keeps the
    log's evaluations up to ``start`` (those of an interrupted attempt after its last
    checkpoint are dropped; with none left, the best model of that attempt too).
    """

    def __init__(
        self,
        eval_env: VecEnv,
        log_dir: pathlib.Path,
        eval_freq: int,
        n_eval_episodes: int,
        start: int = 0,
    ) -> None:
        super().__init__(
            eval_env,
            n_eval_episodes=n_eval_episodes,
            eval_freq=1 if eval_freq > 0 else 0,  # the parent evaluates when _on_step lets it
            log_path=str(log_dir),
            best_model_save_path=str(log_dir),
            callback_on_new_best=SaveVecNormalize(log_dir / "best_vecnormalize.pkl"),
            deterministic=True,
            verbose=0,
        )
        self.every, self.next_eval = int(eval_freq), 0
        log = log_dir / "evaluations.npz"
        if not log.is_file():
            return
        steps, results, lengths = load_evaluations(log)
        keep = steps <= start
        self.evaluations_timesteps = [int(t) for t in steps[keep]]
        self.evaluations_results = [list(r) for r in results[keep]]
        self.evaluations_length = [list(n) for n in lengths[keep]]
        if self.evaluations_results:  # a resumed run: the earlier evaluations and the best
            self.best_mean_reward = float(np.max(np.mean(self.evaluations_results, axis=1)))
            if not keep.all():
                np.savez(
                    log, timesteps=steps[keep], results=results[keep], ep_lengths=lengths[keep]
                )
        else:  # a start from scratch: nothing of an earlier attempt is kept
            for name in (
                "evaluations.npz",
                "best_model.zip",
                "best_vecnormalize.pkl",
                "best_vecnormalize.npz",
            ):
                (log_dir / name).unlink(missing_ok=True)

    def _init_callback(self) -> None:
        super()._init_callback()
        if self.every > 0:
            self.next_eval = (self.model.num_timesteps // self.every + 1) * self.every

    def _on_step(self) -> bool:
        if self.every <= 0 or self.num_timesteps < self.next_eval:
            return True
        self.next_eval = (self.num_timesteps // self.every + 1) * self.every
        self.eval_env.env_method("rewind")
        return super()._on_step()


class ResumableCheckpoint(CheckpointCallback):
    """CheckpointCallback saving model, VecNormalize and replay buffer; keeps one replay buffer.

    ``save_freq`` is in timesteps (all envs together).
    """

    def __init__(self, save_dir: pathlib.Path, save_freq: int, n_envs: int) -> None:
        super().__init__(
            save_freq=max(save_freq // n_envs, 1),
            save_path=str(save_dir),
            name_prefix="rl_model",
            save_replay_buffer=True,
            save_vecnormalize=True,
        )
        self.save_dir = save_dir

    def _on_step(self) -> bool:
        result = super()._on_step()
        if self.n_calls % self.save_freq == 0:
            vec_normalize = self.model.get_vec_normalize_env()
            if vec_normalize is not None:  # the parent saved its pickle
                path = self._checkpoint_path("vecnormalize_", extension="npz")
                save_normalization(vec_normalize, pathlib.Path(path))
            self.prune()
        return result

    def save_now(self) -> None:
        """Write a checkpoint at the current timestep (at the end of training)."""
        self.num_timesteps = self.model.num_timesteps
        self.model.save(self._checkpoint_path(extension="zip"))
        if isinstance(self.model, OffPolicyAlgorithm) and self.model.replay_buffer is not None:
            self.model.save_replay_buffer(self._checkpoint_path("replay_buffer_", extension="pkl"))
        vec_normalize = self.model.get_vec_normalize_env()
        if vec_normalize is not None:
            save_vecnormalize(
                vec_normalize, pathlib.Path(self._checkpoint_path("vecnormalize_", extension="pkl"))
            )
        self.prune()

    def prune(self) -> None:
        """Delete all but the newest replay buffer (they are large; only the newest resumes)."""
        buffers = sorted(self.save_dir.glob("rl_model_replay_buffer_*_steps.pkl"), key=_steps)
        for path in buffers[:-1]:
            path.unlink()


def read_evaluations(log: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """Timesteps ``(n,)`` and cost ``(n,)`` (mean ``-reward`` per step) of ``evaluations.npz``.

    Raises
    ------
    train.runs.RunError
        If the log is unreadable or has no evaluation.
    """
    steps, results, lengths = load_evaluations(log)
    if len(steps) == 0:
        raise RunError(f"{log} holds no evaluation")
    cost = -np.mean(results / np.maximum(lengths, 1), axis=1)
    return steps.astype(float), cost


def _steps(path: pathlib.Path) -> int:
    return int(re.findall(r"_(\d+)_steps", path.name)[-1])


def checkpoints(save_dir: pathlib.Path) -> list[pathlib.Path]:
    """The checkpoints ``rl_model_<n>_steps.zip`` in ``save_dir``, newest (most timesteps) first."""
    found = [p for p in save_dir.glob("rl_model_*_steps.zip") if CHECKPOINT.search(p.name)]
    return sorted(found, key=_steps, reverse=True)


def companions(model: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path | None]:
    """VecNormalize statistics and replay buffer saved with a model file (they may not exist).

    ``checkpoints/rl_model_<n>_steps.zip`` has both; ``eval/best_model.zip`` has
    ``best_vecnormalize.pkl``; the final ``model.zip`` has ``vecnormalize.pkl``.
    """
    if CHECKPOINT.search(model.name):
        n = _steps(model)
        return (
            model.with_name(f"rl_model_vecnormalize_{n}_steps.pkl"),
            model.with_name(f"rl_model_replay_buffer_{n}_steps.pkl"),
        )
    if model.name == "best_model.zip":
        return model.with_name("best_vecnormalize.pkl"), None
    return model.with_name("vecnormalize.pkl"), None
