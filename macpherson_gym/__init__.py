"""macpherson-gym: reinforcement-learning benchmark for active vehicle suspension.

Importing the package registers ``macpherson_gym/QuarterCar-v0`` (and ``McPherson-v0``) with
Gymnasium.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

__version__ = "0.1.0"

_ENVS = {
    "macpherson_gym/McPherson-v0": "macpherson_gym.envs.mcpherson:McPhersonEnv",
    "macpherson_gym/QuarterCar-v0": "macpherson_gym.envs.quarter_car:QuarterCarEnv",
}

for _env_id, _entry_point in _ENVS.items():
    if _env_id not in registry:
        register(id=_env_id, entry_point=_entry_point)
