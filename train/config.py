"""Hyperparameters in rl-zoo3's YAML format, read without ``eval``.

``train/hyperparams/<algo>.yml`` maps full env ids to the keyword arguments of the SB3
algorithm, plus rl-zoo3's own keys: ``n_envs``, ``n_timesteps``, ``policy``, ``normalize``
(``true``, or a string/dict of :class:`~stable_baselines3.common.vec_env.VecNormalize` options),
``policy_kwargs`` (a string such as ``"dict(net_arch=[64, 64], activation_fn=nn.Tanh)"``),
``env_wrapper`` (a dotted class name or a list of names and ``{name: kwargs}``; here limited to
:data:`WRAPPER_MODULES`), schedules ``"lin_<value>"`` and ``train_freq`` as a list. This trainer
also reads ``env_kwargs`` (rl-zoo3 takes env options only on its command line, so the shipped
files set the training distribution with :class:`~macpherson_gym.wrappers.RoadDistribution`).
rl-zoo3 ``eval``\\ s its string fields; :func:`safe_eval` reads them from their syntax tree
instead and accepts only literals (numbers, strings, booleans, ``None``, lists, tuples, dicts,
``dict(...)``) and the names in :data:`ALLOWED_NAMES`.

Examples
--------
>>> safe_eval("dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.5)")
{'net_arch': {'pi': [64, 64], 'vf': [64, 64]}, 'log_std_init': -2.5}
>>> safe_eval("__import__('os')")
Traceback (most recent call last):
...
ValueError: not allowed in a hyperparameter expression: a call of __import__ (only dict(...))
"""

from __future__ import annotations

import ast
import copy
import inspect
import pathlib
from dataclasses import dataclass, field
from typing import Any

import yaml

__all__ = [
    "ALLOWED_NAMES",
    "HYPERPARAMS_DIR",
    "Hyperparams",
    "safe_eval",
    "load_hyperparams",
    "resolve",
    "parse_overrides",
    "env_wrappers",
]

HYPERPARAMS_DIR = pathlib.Path(__file__).resolve().parent / "hyperparams"
#: Names a hyperparameter expression may use, and the ``torch.nn`` class each stands for.
ALLOWED_NAMES = {
    f"{prefix}{name}": name
    for prefix in ("nn.", "th.nn.", "torch.nn.")
    for name in ("Tanh", "ReLU")
}
#: Modules whose wrappers ``env_wrapper`` may name (importing anything else could run code).
WRAPPER_MODULES = ("macpherson_gym.wrappers", "macpherson_gym.agents.residual")
#: rl-zoo3 keys that this trainer does not implement (rl-zoo3 itself does).
UNSUPPORTED = (
    "vec_env_wrapper",
    "callback",
    "frame_stack",
    "monitor_kwargs",
    "replay_buffer_class",
    "replay_buffer_kwargs",
    "noise_type",
    "noise_std",
)
STRING_FIELDS = ("policy_kwargs", "normalize")  # rl-zoo3 writes these as expressions
SCHEDULED = ("learning_rate", "clip_range", "clip_range_vf")
NUMBER = (int, float)


def safe_eval(text: str) -> Any:
    """Value of a hyperparameter expression, allowing only literals and :data:`ALLOWED_NAMES`.

    Parameters
    ----------
    text : str
        An expression as rl-zoo3 writes it, e.g. ``"dict(activation_fn=nn.ReLU)"``.

    Returns
    -------
    Any
        Python literals; an allowed name becomes its ``torch.nn`` class.

    Raises
    ------
    ValueError
        On a syntax error or any construct other than the allowed ones.
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"not a valid hyperparameter expression: {text!r} ({exc.msg})") from exc
    return _value(tree.body)


def _value(node: ast.AST) -> Any:
    if isinstance(node, ast.Constant) and isinstance(node.value, (*NUMBER, str, bool, type(None))):
        return node.value
    if isinstance(node, (ast.List, ast.Tuple)):
        items = [_value(e) for e in node.elts]
        return items if isinstance(node, ast.List) else tuple(items)
    if isinstance(node, ast.Dict):
        keys = [k for k in node.keys if k is not None]
        if len(keys) < len(node.keys):
            raise ValueError("not allowed in a hyperparameter expression: ** unpacking")
        return {_value(k): _value(v) for k, v in zip(keys, node.values, strict=True)}
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        operand = _value(node.operand)
        if isinstance(operand, NUMBER) and not isinstance(operand, bool):
            return -operand if isinstance(node.op, ast.USub) else operand
    if isinstance(node, ast.Call):
        name = ast.unparse(node.func)
        if name != "dict" or node.args or any(k.arg is None for k in node.keywords):
            raise ValueError(
                f"not allowed in a hyperparameter expression: a call of {name} (only dict(...))"
            )
        return {k.arg: _value(k.value) for k in node.keywords}
    if isinstance(node, (ast.Name, ast.Attribute)):
        name = ast.unparse(node)
        if name in ALLOWED_NAMES:
            import torch.nn

            return getattr(torch.nn, ALLOWED_NAMES[name])
        raise ValueError(
            f"not allowed in a hyperparameter expression: name {name!r} "
            f"(allowed: {sorted(ALLOWED_NAMES)})"
        )
    raise ValueError(f"not allowed in a hyperparameter expression: {ast.unparse(node)!r}")


def load_hyperparams(algo: str, env_id: str, path: str | pathlib.Path | None = None) -> dict:
    """The raw YAML entry of ``env_id`` in ``path`` (default ``train/hyperparams/<algo>.yml``).

    Raises
    ------
    ValueError
        If the file is not plain YAML data (a safe load: e.g. ``!!python/object`` tags are
        refused) or has no entry for ``env_id``.
    """
    path = pathlib.Path(path) if path is not None else HYPERPARAMS_DIR / f"{algo}.yml"
    with open(path) as f:
        try:
            table = yaml.safe_load(f)
        except yaml.YAMLError as exc:
            raise ValueError(f"{path} is not plain YAML data: {exc}") from exc
    if not isinstance(table, dict) or env_id not in table:
        known = sorted(table) if isinstance(table, dict) else []
        raise ValueError(f"{path}: no hyperparameters for {env_id!r} (it has {known})")
    return copy.deepcopy(table[env_id])


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """``["key:value", ...]`` (rl-zoo3's ``--hyperparams``) to a dict; values via :func:`safe_eval`.

    A value that is not an expression (e.g. ``lin_3e-4``, ``MlpPolicy``) stays a string, and so
    do ``policy_kwargs`` and ``normalize`` (checked, then kept as rl-zoo3 writes them); tuples
    become lists (YAML).
    """
    out: dict[str, Any] = {}
    for item in items:
        key, sep, text = item.partition(":")
        if not sep or not key:
            raise ValueError(f"hyperparameter override must be key:value, got {item!r}")
        try:
            value = safe_eval(text)
        except ValueError:
            if any(c in text for c in "()[]{}") or key in STRING_FIELDS:
                raise
            value = text
        out[key] = text if key in STRING_FIELDS else _lists(value)
    return out


def _lists(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return [_lists(v) for v in value]
    if isinstance(value, dict):
        return {k: _lists(v) for k, v in value.items()}
    return value


@dataclass
class Hyperparams:
    """A YAML entry split into what the trainer uses and what the algorithm takes."""

    n_envs: int
    n_timesteps: int
    policy: str
    normalize: dict[str, Any] | None  # VecNormalize options; None: no normalisation
    env_kwargs: dict[str, Any]
    algo_kwargs: dict[str, Any] = field(default_factory=dict)  # to the SB3 constructor
    #: ``env_wrapper``: (class, keyword arguments), applied in order to each training env
    env_wrappers: list[tuple[type, dict[str, Any]]] = field(default_factory=list)


def resolve(algo_class: type, raw: dict[str, Any]) -> Hyperparams:
    """Turn a YAML entry (as rl-zoo3 reads it) into :class:`Hyperparams`.

    Raises
    ------
    ValueError
        On an rl-zoo3 key this trainer does not implement, an unknown algorithm argument, or a
        string field that is not a safe expression.
    """
    raw = copy.deepcopy(raw)
    if "n_timesteps" not in raw:
        raise ValueError("hyperparameters need n_timesteps (the training budget)")
    bad = sorted(set(raw) & set(UNSUPPORTED))
    if bad:
        raise ValueError(
            f"hyperparameters {bad} are not supported by train.train (rl-zoo3 has them)"
        )
    kwargs = {
        k: v
        for k, v in raw.items()
        if k not in ("n_envs", "n_timesteps", "policy", "normalize", "env_kwargs", "env_wrapper")
    }
    known = set(inspect.signature(algo_class).parameters) - {"policy", "env"}
    unknown = sorted(set(kwargs) - known)
    if unknown:
        raise ValueError(f"unknown {algo_class.__name__} hyperparameters {unknown}")
    if isinstance(kwargs.get("policy_kwargs"), str):
        kwargs["policy_kwargs"] = safe_eval(kwargs["policy_kwargs"])
    for key in SCHEDULED:
        if isinstance(kwargs.get(key), str):
            kwargs[key] = _linear_schedule(key, kwargs[key])
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    normalize = _normalize(raw.get("normalize", False), kwargs.get("gamma"))
    return Hyperparams(
        n_envs=int(raw.get("n_envs", 1)),
        n_timesteps=int(float(raw["n_timesteps"])),
        policy=str(raw.get("policy", "MlpPolicy")),
        normalize=normalize,
        env_kwargs=dict(raw.get("env_kwargs") or {}),
        algo_kwargs=kwargs,
        env_wrappers=env_wrappers(raw.get("env_wrapper")),
    )


def env_wrappers(value: Any) -> list[tuple[type, dict[str, Any]]]:
    """rl-zoo3's ``env_wrapper``: a dotted class name, or a list of names and
    ``{name: kwargs}`` entries; only classes of :data:`WRAPPER_MODULES` are allowed."""
    import importlib

    import gymnasium as gym

    if value is None:
        return []
    out = []
    for item in value if isinstance(value, list) else [value]:
        name, kwargs = next(iter(item.items())) if isinstance(item, dict) else (item, {})
        module, _, cls_name = str(name).rpartition(".")
        if module not in WRAPPER_MODULES:
            raise ValueError(
                f"env_wrapper {name!r}: only wrappers of {WRAPPER_MODULES} are allowed"
            )
        cls = getattr(importlib.import_module(module), cls_name, None)
        if not (isinstance(cls, type) and issubclass(cls, gym.Wrapper)):
            raise ValueError(f"env_wrapper {name!r} is not a gymnasium wrapper of {module}")
        if not isinstance(kwargs, dict):
            raise ValueError(f"env_wrapper {name!r}: its options must be a dict, got {kwargs!r}")
        out.append((cls, dict(kwargs or {})))
    return out


def _linear_schedule(key: str, text: str):
    from stable_baselines3.common.utils import LinearSchedule

    kind, _, value = text.partition("_")
    try:
        start = float(value)
    except ValueError:
        start = None
    if kind != "lin" or start is None:
        raise ValueError(f"{key}: a schedule must be 'lin_<initial value>', got {text!r}")
    return LinearSchedule(start, 0.0, 1.0)


def _normalize(value: Any, gamma: float | None) -> dict[str, Any] | None:
    if isinstance(value, str):
        value = safe_eval(value)
    if value is False or value is None:
        return None
    options = {} if value is True else value
    if not isinstance(options, dict):
        raise ValueError(
            f"normalize must be a bool or a dict of VecNormalize options, got {value!r}"
        )
    options = dict(options)
    if gamma is not None:  # as rl-zoo3: the return normalisation uses the algorithm's discount
        options["gamma"] = gamma
    return options
