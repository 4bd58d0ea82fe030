"""Stable-Baselines3 ``VecEnv`` over the native batched vector env.

SB3 cannot train on a Gymnasium ``VectorEnv``: it expects ``VecEnv.step`` to return ``dones``
and to reset an env in the *same* step it ends, with the episode's last observation in
``infos[i]["terminal_observation"]`` and ``infos[i]["TimeLimit.truncated"]`` (truncated and not
terminated), as ``DummyVecEnv`` does. :class:`SB3VecEnv` gives exactly that over one
:class:`~macpherson_gym.envs.vector_env.SuspensionVectorEnv`: one kernel call per step, plus one
restricted to the ended envs on the steps where some end. Seeding follows ``DummyVecEnv``
(``seed(s)`` then ``reset()`` seeds env ``i`` with ``s + i``), so its rollouts equal those of a
``DummyVecEnv`` over single envs (the tests check it). ``infos`` hold only those two keys (the
physical ones cost a dict per env per step; use the Gymnasium vector env to get them).
``copy.deepcopy`` and ``pickle`` of the adapter give a copy that continues identically.

Needs the ``train`` extra (SB3, torch); import it explicitly, the library never imports it::

    from macpherson_gym.vector.sb3 import make_vec_env
    venv = make_vec_env("macpherson_gym/McPherson-v0", 64)
"""

from __future__ import annotations

from typing import Any, cast

import gymnasium as gym
import numpy as np

try:
    from stable_baselines3.common.vec_env.base_vec_env import (
        VecEnv,
        VecEnvIndices,
        VecEnvStepReturn,
    )
except ImportError as exc:  # SB3 is not a dependency of the library
    raise ImportError(
        "macpherson_gym.vector.sb3 needs Stable-Baselines3: pip install 'macpherson-gym[train]' "
        "(or pip install stable-baselines3)"
    ) from exc

from ..envs.vector_env import SuspensionVectorEnv

__all__ = ["SB3VecEnv", "make_vec_env"]


class SB3VecEnv(VecEnv):
    """SB3 ``VecEnv`` adapter with same-step resets (see the module docstring).

    Parameters
    ----------
    venv : SuspensionVectorEnv
        The batched env; the adapter owns it from now on (do not step it directly).
    """

    def __init__(self, venv: SuspensionVectorEnv) -> None:
        if not isinstance(venv, SuspensionVectorEnv):
            raise ValueError(f"venv must be a SuspensionVectorEnv, got {type(venv).__name__}")
        self.venv = venv
        self._actions: np.ndarray | None = None
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)

    def reset(self) -> np.ndarray:
        """Start every env (with the seeds and options set since the last reset)."""
        options = [opts or None for opts in self._options]
        self.venv.start_envs(range(self.num_envs), self._seeds, options)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return self.venv.observations()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        obs, rewards, terminated, truncated = self.venv.step_arrays(self._actions)
        dones = terminated | truncated
        cut = (truncated & ~terminated).tolist()  # Python bools: one dict each, ~50 ns
        infos: list[dict[str, Any]] = [{"TimeLimit.truncated": flag} for flag in cut]
        ended = np.flatnonzero(dones)
        if ended.size:
            for i in ended:
                infos[i]["terminal_observation"] = obs[i].copy()
            self.venv.start_envs(ended)  # SB3 resets in the same step
            obs[ended] = self.venv.observations()[ended]
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        values = self.venv.get_attr(attr_name)
        return [values[i] for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Refused: the batched envs share one frozen configuration (``venv.config``)."""
        raise ValueError(
            f"cannot set {attr_name!r}: the batched envs share one frozen EnvConfig; build a new "
            "env with dataclasses.replace(venv.config, ...)"
        )

    def env_method(
        self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs
    ) -> list[Any]:
        """``linear_model``, once per env, as the single env's: nominal, or with
        ``episode=True`` at each env's episode parameters."""
        if method_name != "linear_model":
            raise AttributeError(
                f"the batched envs have no method {method_name!r} to call (only 'linear_model')"
            )
        indices = self._get_indices(indices)
        episode = bool(method_kwargs.pop("episode", method_args[0] if method_args else False))
        if method_args[1:] or method_kwargs:
            raise ValueError("linear_model takes one option, episode (bool)")
        return [self.venv.linear_model(i if episode else None) for i in indices]

    def env_is_wrapped(
        self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None
    ) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


def make_vec_env(env_id: str, n_envs: int, **env_kwargs: Any) -> SB3VecEnv:
    """``n_envs`` envs of ``env_id`` (with the single env's keyword options) as an SB3 VecEnv."""
    venv = gym.make_vec(
        env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **env_kwargs
    )
    return SB3VecEnv(cast(SuspensionVectorEnv, venv.unwrapped))  # SB3VecEnv checks the type
