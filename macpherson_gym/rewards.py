"""Reward terms and their weights.

Reward = -(sum of weighted dimensionless terms), each term ``weight * (quantity / scale)**2``:

=============  =========================================  =====================
term           quantity                                   scale
=============  =========================================  =====================
``comfort``    body acceleration (gravity excluded)       1 m/s^2
``handling``   dynamic tyre load (spring part)            static tyre load
``camber``     camber change                              1 deg
``travel``     suspension travel                          travel limit
``effort``     force command                              force limit
``bump_stop``  bump-stop penetration past the limit       0.01 m
``failure``    1 on the step a simulation diverges        -
=============  =========================================  =====================
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from ._validation import check_range, reject_unknown

__all__ = ["RewardWeights", "make_weights", "TERMS", "BUMP_STOP_SCALE_M", "reward_terms"]

TERMS = ("comfort", "handling", "camber", "travel", "effort", "bump_stop")
BUMP_STOP_SCALE_M = 0.01  # [m] penetration that costs one weight unit


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (dimensionless, all >= 0)."""

    comfort: float = 1.0
    handling: float = 1.0
    camber: float = 0.0
    travel: float = 0.0
    effort: float = 0.0
    bump_stop: float = 0.0
    failure: float = 100.0  # paid once, on the step where the simulation diverges

    def __post_init__(self) -> None:
        for f in fields(self):
            check_range(f.name, getattr(self, f.name), 0.0, 1e9)

    def as_dict(self) -> dict[str, float]:
        """The weights as a plain dict."""
        return asdict(self)


def make_weights(
    spec: RewardWeights | Mapping[str, Any] | None, default: RewardWeights
) -> RewardWeights:
    """Build weights from a config or a dict of overrides applied to ``default``."""
    if spec is None:
        return default
    if isinstance(spec, RewardWeights):
        return spec
    if isinstance(spec, Mapping):
        reject_unknown("reward weight", spec, (f.name for f in fields(RewardWeights)))
        return RewardWeights(**{**default.as_dict(), **spec})
    raise ValueError(f"reward_weights must be a RewardWeights or a dict, got {spec!r}")


def reward_terms(
    weights: RewardWeights,
    body_acc_mps2,
    dynamic_tyre_load_n,
    camber_deg,
    suspension_travel_m,
    action,
    bump_stop_penetration_m,
    static_tyre_load_n,
    travel_limit_m,
) -> dict:
    """Weighted terms (each >= 0, shape of the inputs); the reward is minus their sum."""
    return {
        "comfort": weights.comfort * body_acc_mps2**2,
        "handling": weights.handling * (dynamic_tyre_load_n / static_tyre_load_n) ** 2,
        "camber": weights.camber * camber_deg**2,
        "travel": weights.travel * (suspension_travel_m / travel_limit_m) ** 2,
        "effort": weights.effort * action**2,
        "bump_stop": weights.bump_stop * (bump_stop_penetration_m / BUMP_STOP_SCALE_M) ** 2,
    }
