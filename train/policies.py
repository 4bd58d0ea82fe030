"""Policies a hyperparameter file may name beside SB3's ``MlpPolicy`` (no import from YAML).

``LinearMlpPolicy`` (PPO): the action's mean is ``MLP(x) + W_lin @ x``, ``x`` the
(normalised) observation, ``W_lin`` starting at zero: a linear path beside the MLP. The optimal
law of the linear preview problem is linear in the state and the preview
(:func:`macpherson_gym.agents.lqr.preview_lqr_gains`); a tanh MLP must build it from
saturating units, while the linear path holds it directly. It is built as SB3's policy with an
extractor whose actor latent is ``[hidden, x]``, so the action head (one linear layer) is
``W_h @ hidden + W_lin @ x + b``; the export splits the head into the last layer and
``linear_w`` (:func:`split_linear_path`, the schema of :mod:`macpherson_gym.agents.policy`).
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np
import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import MlpExtractor

__all__ = ["POLICIES", "LinearMlpPolicy", "policy_class", "split_linear_path"]


class LinearPathExtractor(MlpExtractor):
    """SB3's MLP extractor whose actor latent is ``[policy_net(x), x]``."""

    def __init__(self, feature_dim: int, *args: Any, **kwargs: Any) -> None:
        super().__init__(feature_dim, *args, **kwargs)
        self.hidden_dim_pi = self.latent_dim_pi
        self.latent_dim_pi += feature_dim

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        return th.cat([self.policy_net(features), features], dim=-1)


class LinearMlpPolicy(ActorCriticPolicy):
    """PPO's MLP policy with a linear path from the observation to the action's mean
    (initialised to zero, so the policy starts as the plain MLP does)."""

    def _build_mlp_extractor(self) -> None:
        self.mlp_extractor = LinearPathExtractor(
            self.features_dim,
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            device=self.device,
        )

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        hidden = self.mlp_extractor.hidden_dim_pi
        head = cast(th.nn.Linear, self.action_net)
        with th.no_grad():
            head.weight[:, hidden:] = 0.0


#: the policies a YAML's ``policy`` may name, per algorithm (SB3's own aliases as strings)
POLICIES: dict[str, dict[str, Any]] = {
    "ppo": {"MlpPolicy": "MlpPolicy", "LinearMlpPolicy": LinearMlpPolicy},
    "sac": {"MlpPolicy": "MlpPolicy"},
}


def policy_class(algo: str, name: str) -> Any:
    """What SB3's ``policy`` argument gets for the YAML's ``policy`` name.

    Raises
    ------
    ValueError
        For a name not in :data:`POLICIES` for ``algo``.
    """
    allowed = POLICIES.get(algo, {})
    if name not in allowed:
        raise ValueError(f"policy must be one of {sorted(allowed)} for {algo}, got {name!r}")
    return allowed[name]


def split_linear_path(policy: Any, arrays: dict[str, Any]) -> dict[str, Any]:
    """``arrays`` (the schema's layers of ``policy``) with a :class:`LinearMlpPolicy`'s head
    split into the last layer on the hidden units and ``linear_w``; unchanged otherwise."""
    if not isinstance(policy, LinearMlpPolicy):
        return arrays
    last = f"w{int(arrays['n_layers']) - 1}"
    hidden = policy.mlp_extractor.hidden_dim_pi
    head = np.asarray(arrays[last])
    return {**arrays, last: head[:, :hidden], "linear_w": head[:, hidden:]}
