"""Reward terms and their weights: :data:`TERM_TABLE`, the one definition of the reward.

Reward = -(sum of weighted dimensionless terms), each term ``weight * (signal / scale)**2``:

================  ============================================  =================
term              quantity                                      scale
================  ============================================  =================
``comfort``       body acceleration (gravity excluded)          1 m/s^2
``handling``      dynamic tyre load (the env's ``tyre_load``)   static tyre load
``camber``        camber change                                 1 deg
``travel``        suspension travel                             travel limit
``effort``        force command                                 force limit
``bump_stop``     bump-stop penetration past the limit          0.01 m
``contact_loss``  1 while the tyre is off the road, else 0       1 (-)
``failure``       1 on the step a simulation diverges           -
================  ============================================  =================

:data:`TERM_TABLE` drives everything that depends on the terms: the compiled reward of the step
kernel (:mod:`.envs.step_kernel`, its signal and scale indices), the ``reward_terms`` infos, the
linear model's stage cost (:mod:`.envs.linear_model`) and :func:`reward_terms`; the tests check
this table and the envs' docstring tables against it. Adding a term is one :class:`Term` entry
plus its field (the default weight) in :class:`RewardWeights`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any, NamedTuple

from ._validation import check_range, reject_unknown

__all__ = [
    "Term",
    "TERM_TABLE",
    "TERMS",
    "ACTION",
    "BUMP_STOP_SCALE_M",
    "RewardWeights",
    "make_weights",
    "reward_terms",
]

ACTION = "action"  # the signal of a term on the (clipped, dimensionless) action
BUMP_STOP_SCALE_M = 0.01  # [m] penetration that costs one weight unit


class Term(NamedTuple):
    """One reward term: ``weight * (signal / scale)**2``.

    Attributes
    ----------
    name : str
        Key in :class:`RewardWeights` and in ``info["reward_terms"]``.
    signal : str
        An output (``kernel_support.OUTPUTS``), after the step, or :data:`ACTION`.
    scale : str or float
        A parameter common to the models (``kernel_support.COMMON_PARAMS``, e.g.
        ``"travel_limit_m"``), or a constant in the signal's unit.
    quantity : str
        What is squared, as the envs' docstring tables say it (scale included).
    linear : bool
        Whether the linear model's stage cost holds it (a smooth signal about the equilibrium).
    """

    name: str
    signal: str
    scale: str | float
    quantity: str
    linear: bool = True


#: The reward terms, in the order of ``info["reward_terms"]`` (the failure term, paid once on a
#: diverging step, is not a signal and follows them).
TERM_TABLE = (
    Term("comfort", "body_acc_mps2", 1.0, "body acceleration / (1 m/s^2)"),
    Term(
        "handling",
        "dynamic_tyre_load_n",
        "static_tyre_load_n",
        "dynamic tyre load / static tyre load",
    ),
    Term("camber", "camber_deg", 1.0, "camber change / 1 deg"),
    Term("travel", "suspension_travel_m", "travel_limit_m", "suspension travel / travel limit"),
    Term("effort", ACTION, 1.0, "action (force command / force limit)"),
    Term(
        "bump_stop",
        "bump_stop_penetration_m",
        BUMP_STOP_SCALE_M,
        "bump-stop penetration / 0.01 m",
        linear=False,
    ),
    Term("contact_loss", "tyre_airborne", 1.0, "1 while the tyre is off the road", linear=False),
)
TERMS = tuple(term.name for term in TERM_TABLE)


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (dimensionless, all >= 0): one field per :data:`TERMS` entry,
    in order, then ``failure``."""

    comfort: float = 1.0
    handling: float = 1.0
    camber: float = 0.0
    travel: float = 0.0
    effort: float = 0.0
    bump_stop: float = 0.0
    contact_loss: float = 0.0
    failure: float = 100.0  # paid once, on the step where the simulation diverges

    def __post_init__(self) -> None:
        for f in fields(self):
            check_range(f.name, getattr(self, f.name), 0.0, 1e9)

    def as_dict(self) -> dict[str, float]:
        """The weights as a plain dict."""
        return asdict(self)


if tuple(f.name for f in fields(RewardWeights)) != TERMS + ("failure",):
    raise AssertionError("RewardWeights must have one field per TERM_TABLE entry, then failure")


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


def reward_terms(weights: RewardWeights, outputs: Mapping[str, Any], action, params) -> dict:
    """Weighted terms (each >= 0); the reward is minus their sum (numpy, for checks and tools).

    Parameters
    ----------
    weights : RewardWeights
    outputs : mapping
        The signals of :data:`TERM_TABLE` by output name (floats or arrays in the outputs'
        units, e.g. the infos or a model's ``outputs``).
    action : float or ndarray
        The clipped action [-].
    params : object
        Has the parameters the scales name (``static_tyre_load_n`` [N], ``travel_limit_m``
        [m]), floats or arrays broadcastable with the signals.

    Returns
    -------
    dict
        ``{name: weight * (signal / scale)**2}`` in :data:`TERMS` order; the same numbers as
        the step kernel's (minus) ``info["reward_terms"]``.
    """
    terms = {}
    for term in TERM_TABLE:
        value = action if term.signal == ACTION else outputs[term.signal]
        scale = getattr(params, term.scale) if isinstance(term.scale, str) else term.scale
        ratio = value / scale
        terms[term.name] = getattr(weights, term.name) * (ratio * ratio)
    return terms
