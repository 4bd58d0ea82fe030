"""Search spaces of :mod:`train.sweep`: YAML data, checked when the study is created.

A space file (default ``train/hyperparams/<algo>_space.yml``) maps hyperparameter names to
distributions; nothing in it is evaluated or imported::

    learning_rate: {type: float, low: 3.0e-5, high: 3.0e-4, log: true}
    n_epochs: {type: int, low: 3, high: 20}
    batch_size: {type: categorical, choices: [64, 128, 256]}
    policy_kwargs.log_std_init: {type: float, low: -3.5, high: -1.5}

A name is a keyword argument of the algorithm (as in the hyperparameter YAML), ``n_envs``,
``seed`` (the run seed of ``train.train``) or ``policy_kwargs.<argument of the policy>``, which
is set inside the YAML's ``policy_kwargs`` expression (a choice that names an activation such as
``nn.ReLU`` goes in as that name). ``float`` and ``int`` take ``low``, ``high`` and optional
``log`` (``low > 0``) or ``step``; ``categorical`` takes ``choices`` (any YAML data: lists and
mappings are offered to Optuna as their JSON text). Values must lie in :data:`BOUNDS` where the
name has bounds. Errors are ``ValueError`` naming the field and the allowed range.
"""

from __future__ import annotations

import ast
import inspect
import json
import math
import pathlib
from dataclasses import dataclass
from typing import Any

import yaml

from train import config as cfg

__all__ = ["BOUNDS", "Param", "space_path", "load_space", "check_space", "suggest", "apply"]

INF = math.inf
#: name: (low, high, integer); a value must lie in [low, high] (a ")" end excludes it, below)
BOUNDS: dict[str, tuple[float, float, bool]] = {
    "learning_rate": (0.0, 1.0, False),
    "gamma": (0.0, 1.0, False),
    "gae_lambda": (0.0, 1.0, False),
    "clip_range": (0.0, 1.0, False),
    "ent_coef": (0.0, 1.0, False),
    "vf_coef": (0.0, INF, False),
    "max_grad_norm": (0.0, INF, False),
    "tau": (0.0, 1.0, False),
    "n_steps": (2, INF, True),
    "batch_size": (2, INF, True),
    "n_epochs": (1, INF, True),
    "learning_starts": (0, INF, True),
    "buffer_size": (1, INF, True),
    "train_freq": (1, INF, True),
    "gradient_steps": (-1, INF, True),
    "target_update_interval": (1, INF, True),
    "n_envs": (1, 1000, True),  # train.envs.train_seed: at most 1000 road seeds per run
    "seed": (0, 999, True),  # train.envs.train_seed: run seeds in [0, 1000)
}
#: bounds that exclude their end: a learning rate of 0, a gamma of 0, ...
OPEN_LOW = {"learning_rate", "gamma", "clip_range", "max_grad_norm", "tau"}
#: the trainer or the sweep sets these, not the space
FIXED = {"policy", "env", "seed_", "device", "verbose", "tensorboard_log", "_init_setup_model",
         "policy_kwargs", "n_timesteps", "env_wrapper", "normalize", "env_kwargs"}  # fmt: skip
KINDS = ("float", "int", "categorical")


@dataclass(frozen=True)
class Param:
    """One dimension of the space: ``kind`` in :data:`KINDS` and its range or choices."""

    name: str
    kind: str
    low: float | None = None
    high: float | None = None
    log: bool = False
    step: float | None = None
    choices: tuple[Any, ...] = ()


def space_path(algo: str) -> pathlib.Path:
    """The shipped default space of ``algo``: ``train/hyperparams/<algo>_space.yml``."""
    return cfg.HYPERPARAMS_DIR / f"{algo}_space.yml"


def load_space(path: pathlib.Path) -> dict[str, Any]:
    """The space file as plain data (a safe YAML load), unchecked: see :func:`check_space`."""
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"{path} is not plain YAML data: {exc}") from exc
    if not isinstance(data, dict) or not data:
        raise ValueError(f"{path}: a search space is a non-empty mapping of names to ranges")
    return data


def _names(algo_class: type) -> tuple[set[str], set[str]]:
    """Names the space may set: the algorithm's arguments, and its MlpPolicy's."""
    algo = set(inspect.signature(algo_class).parameters) - FIXED
    policy_class = algo_class.policy_aliases["MlpPolicy"]  # type: ignore[attr-defined]
    policy = set(inspect.signature(policy_class).parameters)
    policy -= {"observation_space", "action_space", "lr_schedule"}
    return algo | {"n_envs", "seed"}, policy


def _check_value(name: str, field: str, value: Any) -> None:
    if name not in BOUNDS or not isinstance(value, (int, float)) or isinstance(value, bool):
        if name in BOUNDS and BOUNDS[name][2]:
            raise ValueError(f"search space {name}: {field} must be an integer, got {value!r}")
        return
    low, high, integer = BOUNDS[name]
    left = "(" if name in OPEN_LOW else "["
    ok = (value > low if name in OPEN_LOW else value >= low) and value <= high
    if integer and not isinstance(value, int):
        ok = False
    if not ok:
        kind = "an integer" if integer else "a number"
        raise ValueError(
            f"search space {name}: {field} must be {kind} in {left}{low:g}, {high:g}], "
            f"got {value!r}"
        )


def _param(name: str, spec: Any) -> Param:
    if not isinstance(spec, dict) or spec.get("type") not in KINDS:
        raise ValueError(
            f"search space {name}: must be a mapping with type one of {KINDS}, got {spec!r}"
        )
    kind = spec["type"]
    ranged = {"type", "low", "high", "log", "step"}
    allowed = {"type", "choices"} if kind == "categorical" else ranged
    extra = sorted(set(spec) - allowed)
    if extra:
        raise ValueError(f"search space {name}: unknown keys {extra} (allowed {sorted(allowed)})")
    if kind == "categorical":
        choices = spec.get("choices")
        if not isinstance(choices, list) or not choices:
            raise ValueError(f"search space {name}: choices must be a non-empty list")
        texts = [json.dumps(c, sort_keys=True) for c in choices]
        if len(set(texts)) < len(texts):
            raise ValueError(f"search space {name}: choices must differ, got {choices}")
        for value in choices:
            _check_value(name, "each choice", value)
        return Param(name, kind, choices=tuple(choices))
    number = int if kind == "int" else (int, float)
    ends: list[float] = []
    for field in ("low", "high"):
        value = spec.get(field)
        if not isinstance(value, number) or isinstance(value, bool):
            raise ValueError(f"search space {name}: {field} must be a {kind}, got {value!r}")
        _check_value(name, field, value)
        ends.append(value)
    low, high = ends
    if not low < high:
        raise ValueError(f"search space {name}: low must be below high, got [{low}, {high}]")
    log, step = spec.get("log", False), spec.get("step")
    if not isinstance(log, bool):
        raise ValueError(f"search space {name}: log must be true or false, got {log!r}")
    if log and low <= 0:
        raise ValueError(f"search space {name}: log needs low in (0, high), got {low}")
    if step is not None:
        bad = not isinstance(step, number) or isinstance(step, bool)
        if log or bad or not 0 < step <= high - low:
            raise ValueError(
                f"search space {name}: step must be a {kind} in (0, {high - low:g}] without "
                f"log, got {step!r}"
            )
    return Param(name, kind, float(low), float(high), log, step)


def check_space(algo_class: type, data: dict[str, Any]) -> dict[str, Param]:
    """The checked space of ``data`` (:func:`load_space`) for ``algo_class`` (PPO or SAC).

    Raises
    ------
    ValueError
        On a name the algorithm, its policy or the sweep does not take, or a range outside
        :data:`BOUNDS`, naming the field and the allowed range.
    """
    algo_names, policy_names = _names(algo_class)
    out = {}
    for name, spec in data.items():
        head, dot, tail = str(name).partition(".")
        if dot and head == "policy_kwargs":
            if tail not in policy_names:
                raise ValueError(
                    f"search space {name}: not an argument of {algo_class.__name__}'s MlpPolicy "
                    f"(allowed policy_kwargs.<one of {sorted(policy_names)}>)"
                )
        elif name not in algo_names:
            raise ValueError(
                f"search space {name}: not a hyperparameter of {algo_class.__name__} "
                f"(allowed: {sorted(algo_names)} or policy_kwargs.<argument>)"
            )
        out[str(name)] = _param(str(name), spec)
    return out


def suggest(trial: Any, space: dict[str, Param]) -> dict[str, Any]:
    """One sample of ``space`` from an Optuna trial: name -> value (choices decoded)."""
    out: dict[str, Any] = {}
    for name, p in space.items():
        if p.kind == "categorical":
            texts = [json.dumps(c, sort_keys=True) for c in p.choices]
            plain = all(c is None or isinstance(c, (bool, int, float, str)) for c in p.choices)
            if plain:
                out[name] = trial.suggest_categorical(name, list(p.choices))
            else:
                out[name] = json.loads(trial.suggest_categorical(name, texts))
        elif p.kind == "int":
            assert p.low is not None and p.high is not None
            step = int(p.step or 1)
            out[name] = trial.suggest_int(name, int(p.low), int(p.high), step=step, log=p.log)
        else:
            out[name] = trial.suggest_float(name, p.low, p.high, step=p.step, log=p.log)
    return out


def apply(entry: dict[str, Any], values: dict[str, Any]) -> dict[str, Any]:
    """The hyperparameter entry ``entry`` with the sampled ``values`` set (``seed`` excluded:
    it is the run seed, not a hyperparameter); ``policy_kwargs.<key>`` edits the expression."""
    out = dict(entry)
    for name, value in values.items():
        head, dot, tail = name.partition(".")
        if dot and head == "policy_kwargs":
            out["policy_kwargs"] = set_policy_kwarg(out.get("policy_kwargs"), tail, value)
        elif name != "seed":
            out[name] = value
    return out


def set_policy_kwarg(text: str | None, key: str, value: Any) -> str:
    """``policy_kwargs`` expression ``text`` (``dict(...)``) with ``key=value`` set; a string
    value that is one of :data:`train.config.ALLOWED_NAMES` goes in as that name.

    >>> set_policy_kwarg("dict(activation_fn=nn.Tanh, log_std_init=-2.5)", "log_std_init", -3.0)
    'dict(activation_fn=nn.Tanh, log_std_init=-3.0)'
    >>> set_policy_kwarg(None, "activation_fn", "nn.ReLU")
    'dict(activation_fn=nn.ReLU)'
    """
    text = "dict()" if text is None else text
    if not isinstance(text, str):
        raise ValueError(f"policy_kwargs must be a dict(...) expression, got {text!r}")
    cfg.safe_eval(text)  # only literals and the allowed names
    tree = ast.parse(text.strip(), mode="eval")
    call = tree.body
    if not (isinstance(call, ast.Call) and ast.unparse(call.func) == "dict"):
        raise ValueError(f"policy_kwargs must be a dict(...) expression, got {text!r}")
    source = value if isinstance(value, str) and value in cfg.ALLOWED_NAMES else repr(value)
    node = ast.parse(source, mode="eval").body
    for keyword in call.keywords:
        if keyword.arg == key:
            keyword.value = node
            break
    else:
        call.keywords.append(ast.keyword(key, node))
    out = ast.unparse(tree)
    cfg.safe_eval(out)
    return out
