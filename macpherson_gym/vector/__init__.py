"""Batched vector envs (:mod:`macpherson_gym.envs.vector_env`) and, in :mod:`.sb3`, their
Stable-Baselines3 adapter (import it explicitly; it needs SB3, which the library never imports).
"""

from __future__ import annotations

from ..envs.vector_env import McPhersonVectorEnv, QuarterCarVectorEnv, SuspensionVectorEnv

__all__ = ["SuspensionVectorEnv", "McPhersonVectorEnv", "QuarterCarVectorEnv"]
