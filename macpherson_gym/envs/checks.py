"""Checks of env options and actions that need more than a range: speed, randomize, actions.

Each raises `ValueError` naming the field and what is allowed, at construction (options) or at
the call (actions), before anything changes.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .._validation import check_range, reject_unknown

__all__ = [
    "check_speed",
    "check_randomize",
    "check_action",
    "check_actions",
    "check_scaled_action",
    "scale_actions",
    "check_training_options",
    "resolve_params",
    "ALL_CORNERS_MAX",
    "REWARD_NORMALIZATIONS",
    "PASSIVE_COST_FLOOR",
]

#: up to this many randomised parameters, every corner of their box of factors is checked at
#: construction; beyond, each factor's two ends (the others nominal) and the all-low and
#: all-high corners (a McPherson parameter set takes ~10 ms to build and check)
ALL_CORNERS_MAX = 6
_REAL = "iuf"  # numpy dtype kinds of real numbers
#: ``reward_normalization``: none, or each reward divided by the passive car's cost on the
#: same episode (:mod:`.passive_kernel`)
REWARD_NORMALIZATIONS = ("none", "passive")
PASSIVE_COST_FLOOR = 0.01  # [cost per step] default floor of the passive divisor


def check_speed(speed: Any, name: str) -> tuple[float, float]:
    """``(low, high)`` [m/s] of a speed or a ``(low, high)`` speed range, each in [0.5, 100]."""
    if np.ndim(speed) == 0 and not isinstance(speed, (str, bytes)):
        lo = hi = speed
    elif isinstance(speed, (tuple, list, np.ndarray)) and len(speed) == 2:
        lo, hi = speed
    else:
        raise ValueError(f"{name} must be a speed [m/s] or a (low, high) range, got {speed!r}")
    check_range(name, lo, 0.5, 100.0)
    check_range(name, hi, 0.5, 100.0)
    if hi < lo:
        raise ValueError(f"{name} range is reversed: low {lo!r} > high {hi!r}")
    return float(lo), float(hi)


def check_randomize(randomize: Mapping | None, nominal: Any) -> dict[str, tuple[float, float]]:
    """Per-episode factor ranges ``{field: (low, high)}`` on the fields of ``nominal``.

    Every draw lies in the box of the factor ranges, so its corners are built and checked (the
    parameters' checks bound each field or are monotone in them, so the corners bound the box;
    see :data:`ALL_CORNERS_MAX`): a range that could draw invalid parameters raises here, not
    at some later reset.
    """
    if not randomize:
        return {}
    reject_unknown("randomize parameter", randomize, (f.name for f in dataclasses.fields(nominal)))
    out = {}
    for name in sorted(randomize):
        field, r = f"randomize[{name!r}]", randomize[name]
        if not isinstance(r, (tuple, list)) or len(r) != 2:
            raise ValueError(f"{field} must be a (low, high) range of factors, got {r!r}")
        check_range(field, r[0], 0.0, 10.0, low_open=True)
        check_range(field, r[1], r[0], 10.0)
        out[name] = (float(r[0]), float(r[1]))
    ranges = list(out.values())
    if len(out) <= ALL_CORNERS_MAX:
        corners = [list(c) for c in itertools.product(*ranges)]
    else:
        ones = [1.0] * len(ranges)
        corners = [ones[:i] + [r[j]] + ones[i + 1 :] for i, r in enumerate(ranges) for j in (0, 1)]
        corners += [[r[0] for r in ranges], [r[1] for r in ranges]]
    for corner in corners:
        factors = dict(zip(out, corner, strict=True))
        try:
            nominal.replace(**{k: getattr(nominal, k) * f for k, f in factors.items()})
        except ValueError as exc:
            raise ValueError(
                f"randomize can draw invalid parameters: at the factors {factors}: {exc}"
            ) from None
    return out


def check_action(action: Any) -> float:
    """One action as a float clipped to [-1, 1]; `ValueError` unless it is one finite real."""
    try:  # numpy arrays and scalars: the fast path (one dtype check on top of the conversion)
        value = float(action.item()) if action.dtype.kind in _REAL else None
    except AttributeError:  # a Python number, a list, ...
        value = _other_action(action)
    except ValueError:  # .item() of an array of another size than 1
        raise ValueError(f"action must have shape (1,), got shape {action.shape}") from None
    if value is None:
        raise ValueError(f"action must be a real number, got {action!r:.80}")
    if not math.isfinite(value):
        raise ValueError(f"action must be finite, got {value!r}")
    return min(max(value, -1.0), 1.0)


def _other_action(action: Any) -> float | None:
    if isinstance(action, (float, int)) and not isinstance(action, bool):
        return float(action)
    a = None if isinstance(action, (str, bytes)) else np.asarray(action)
    if a is None or a.dtype.kind not in _REAL:
        return None
    if a.size != 1:
        raise ValueError(f"action must have shape (1,), got shape {a.shape}")
    return float(a.reshape(-1)[0])


def check_scaled_action(action: Any, scale: np.float32) -> float:
    """:func:`check_action` of ``scale`` times the action, the product in float32 (as
    :class:`~macpherson_gym.wrappers.ActionScale` computes it), then clipped to [-1, 1]."""
    check_action(action)  # an invalid action's error, before any conversion
    return check_action(np.asarray(action, dtype=np.float32) * scale)


def scale_actions(actions: Any, scale: np.float32, num_envs: int) -> np.ndarray:
    """``scale`` times a batch of actions (checked by :func:`check_actions`), the product in
    float32 as for :func:`check_scaled_action`, as float64 of shape ``(num_envs,)``."""
    check_actions(actions, num_envs)
    scaled = np.asarray(actions, dtype=np.float32).reshape(num_envs) * scale
    return scaled.astype(float)


def check_training_options(action_scale: Any, normalization: Any, floor: Any) -> None:
    """``action_scale`` in (0, 1], ``reward_normalization`` one of
    :data:`REWARD_NORMALIZATIONS`, ``passive_cost_floor`` in (0, 1e3] and only with
    ``"passive"`` (it would be ignored otherwise)."""
    check_range("action_scale", action_scale, 0.0, 1.0, low_open=True)
    if normalization not in REWARD_NORMALIZATIONS:
        raise ValueError(
            f"reward_normalization must be one of {REWARD_NORMALIZATIONS}, got {normalization!r}"
        )
    check_range("passive_cost_floor", floor, 0.0, 1e3, low_open=True)
    if normalization == "none" and float(floor) != PASSIVE_COST_FLOOR:
        raise ValueError(
            "passive_cost_floor needs reward_normalization='passive' (it floors the passive "
            f"car's cost), got passive_cost_floor={floor!r}"
        )


def check_actions(actions: Any, num_envs: int) -> np.ndarray:
    """A batch of actions as float64 of shape ``(num_envs,)`` (not yet clipped)."""
    a = None if isinstance(actions, (str, bytes)) else np.asarray(actions)
    if a is None or a.dtype.kind not in _REAL:
        raise ValueError(f"actions must be real numbers, got {actions!r:.80}")
    if a.shape not in ((num_envs, 1), (num_envs,)):
        raise ValueError(f"actions must have shape ({num_envs}, 1), got {a.shape}")
    return a.astype(float, copy=False).reshape(num_envs)


def resolve_params(entry: Any, preset: str | None, params: Any) -> Any:
    """The env's parameters: ``params`` (of the model's parameter class, scalar fields) or the
    preset ``preset`` (default: the model entry's default preset)."""
    if preset is not None and params is not None:
        raise ValueError("give either preset or params, not both")
    if params is None:
        return entry.module.preset(preset or entry.default_preset)
    expected = type(entry.module.preset(entry.default_preset))
    if not isinstance(params, expected):
        raise ValueError(f"params must be a {expected.__name__}, got {type(params).__name__}")
    for f in (f for f in dataclasses.fields(params) if f.init):
        if np.ndim(getattr(params, f.name)) != 0:
            raise ValueError(
                f"params.{f.name} must be a number in an env (arrays are for batched model "
                f"calls), got shape {np.shape(getattr(params, f.name))}"
            )
    return params
