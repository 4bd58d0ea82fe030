"""Adapters of the batched vector envs to other libraries' vector APIs.

The vector envs themselves are :mod:`macpherson_gym.envs.vector_env` (``gym.make_vec``);
:mod:`.sb3` adapts them to Stable-Baselines3 (import it explicitly: it needs SB3, which the
library never imports).
"""
