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

from .versions import ENV_IDS

#: the registered ids of the v0 envs (the classes' own defaults)
_ENVS = {env_id: entry for env_id, (entry, _, options) in ENV_IDS.items() if not options}

for _env_id, (_entry_point, _vector_entry_point, _options) in ENV_IDS.items():
    if _env_id not in registry:
        register(
            id=_env_id,
            entry_point=_entry_point,
            vector_entry_point=_vector_entry_point,
            kwargs=_options,
        )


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
    "versions",
    "wk_filter",
    "wrappers",
)


def __getattr__(name: str) -> ModuleType:
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *_SUBMODULES])
