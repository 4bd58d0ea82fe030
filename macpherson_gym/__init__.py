"""macpherson-gym: reinforcement-learning benchmark for active vehicle suspension.

Importing the package registers ``macpherson_gym/QuarterCar-v0`` (and ``McPherson-v0``) with
Gymnasium, each with a native batched vector env: ``gym.make_vec(id, num_envs=N)`` builds a
:class:`~macpherson_gym.envs.vector_env.SuspensionVectorEnv`.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

_ENVS = {
    "macpherson_gym/McPherson-v0": "macpherson_gym.envs.mcpherson:McPhersonEnv",
    "macpherson_gym/QuarterCar-v0": "macpherson_gym.envs.quarter_car:QuarterCarEnv",
}

_VECTOR_ENVS = {
    "macpherson_gym/McPherson-v0": "macpherson_gym.envs.vector_env:McPhersonVectorEnv",
    "macpherson_gym/QuarterCar-v0": "macpherson_gym.envs.vector_env:QuarterCarVectorEnv",
}

for _env_id, _entry_point in _ENVS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point, vector_entry_point=_VECTOR_ENVS[_env_id])


#: subpackages and modules reachable as attributes right after ``import macpherson_gym``
#: (imported on first use, so that importing the package stays light)
_SUBMODULES = (
    "actuator",
    "agents",
    "envs",
    "evaluation",
    "metrics",
    "models",
    "render",
    "response",
    "rewards",
    "road_spec",
    "roads",
    "scoring",
    "sim",
    "vector",
    "wk_filter",
    "wrappers",
)


def __getattr__(name: str) -> ModuleType:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_SUBMODULES])
