"""Callbacks: evaluation on fixed episodes (resumable logs) and checkpoints that resume.

Files of a run folder written here (``eval/`` and ``checkpoints/``):

- ``eval/evaluations.npz``: SB3's evaluation log (``timesteps``, ``results`` = episode returns
  and ``ep_lengths``, one row per evaluation); cost = ``-results / ep_lengths``.
- ``eval/best_model.zip`` and ``eval/best_vecnormalize.pkl``: the best evaluated policy.
- ``checkpoints/rl_model_<n>_steps.zip`` (+ ``rl_model_vecnormalize_<n>_steps.pkl`` and, for
  off-policy algorithms, the newest ``rl_model_replay_buffer_<n>_steps.pkl`` only).
"""

from __future__ import annotations

import pathlib
import re

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecEnv

__all__ = [
    "FixedEpisodesEval",
    "SaveVecNormalize",
    "ResumableCheckpoint",
    "latest_checkpoint",
    "companions",
]

CHECKPOINT = re.compile(r"rl_model_(\d+)_steps\.zip$")


class SaveVecNormalize(BaseCallback):
    """Save the training env's VecNormalize statistics to ``path`` (on each new best model)."""

    def __init__(self, path: pathlib.Path) -> None:
        super().__init__()
        self.path = path

    def _on_step(self) -> bool:
        vec_normalize = self.model.get_vec_normalize_env()
        if vec_normalize is not None:
            vec_normalize.save(str(self.path))
        return True


class FixedEpisodesEval(EvalCallback):
    """EvalCallback that plays the same episodes at every evaluation and resumes its log.

    The evaluation env must come from :func:`train.envs.make_eval_env` (its seeds are rewound
    before each evaluation). It evaluates whenever the timestep count reaches a multiple of
    ``eval_freq`` (all envs together; 0: never), so resumed runs and runs of other seeds are
    evaluated at the same timesteps.
    """

    def __init__(
        self, eval_env: VecEnv, log_dir: pathlib.Path, eval_freq: int, n_eval_episodes: int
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
        if log.is_file():  # a resumed run: keep the earlier evaluations and the best so far
            with np.load(log) as f:
                self.evaluations_timesteps = [int(t) for t in f["timesteps"]]
                self.evaluations_results = [list(r) for r in f["results"]]
                self.evaluations_length = [list(n) for n in f["ep_lengths"]]
            if self.evaluations_results:
                self.best_mean_reward = float(np.max(np.mean(self.evaluations_results, axis=1)))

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
            vec_normalize.save(self._checkpoint_path("vecnormalize_", extension="pkl"))
        self.prune()

    def prune(self) -> None:
        """Delete all but the newest replay buffer (they are large; only the newest resumes)."""
        buffers = sorted(self.save_dir.glob("rl_model_replay_buffer_*_steps.pkl"), key=_steps)
        for path in buffers[:-1]:
            path.unlink()


def read_evaluations(log: pathlib.Path) -> tuple[np.ndarray, np.ndarray]:
    """Timesteps ``(n,)`` and cost ``(n,)`` (mean ``-reward`` per step) of ``evaluations.npz``."""
    with np.load(log) as f:
        cost = -np.mean(f["results"] / np.maximum(f["ep_lengths"], 1), axis=1)
        return np.asarray(f["timesteps"], float), cost


def _steps(path: pathlib.Path) -> int:
    return int(re.findall(r"_(\d+)_steps", path.name)[-1])


def latest_checkpoint(save_dir: pathlib.Path) -> pathlib.Path | None:
    """The checkpoint with the most timesteps in ``save_dir``, or None."""
    found = [p for p in save_dir.glob("rl_model_*_steps.zip") if CHECKPOINT.search(p.name)]
    return max(found, key=_steps) if found else None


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
