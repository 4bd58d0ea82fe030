"""The env attributes that restate its configuration (shortcuts to the config's fields), as the
single env has them and the vector env's ``get_attr`` gives them."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .config import EnvConfig

__all__ = ["env_attributes", "vector_attribute"]


def env_attributes(config: EnvConfig) -> dict[str, Any]:
    """The env's public attributes that restate its config (its shortcuts to the fields)."""
    return {
        "nominal_params": config.params,
        "road": config.road,
        "speed": config.speed,
        "integrator": config.integrator,
        "duration_s": config.duration_s,
        "max_steps": config.max_steps,
        "actuator": config.actuator,
        "observation_mode": config.observation,
        "observation_names": config.observation_names,
        "preview": config.preview,
        "sensor_noise": config.sensor_noise,
        "weights": config.reward_weights,
        "randomize": dict(config.randomize),
        "info_loads": config.info_loads,
    }


def vector_attribute(venv: Any, name: str) -> tuple[Any, ...]:
    """Attribute ``name`` of every env of a :class:`~.vector_env.SuspensionVectorEnv` as the
    single envs have it (``SyncVectorEnv.get_attr``): ``params``/``episode_params`` and
    ``np_random`` per env; ``config``, its shortcuts (:func:`env_attributes`) and the single
    env's spaces, shared.

    Raises
    ------
    AttributeError
        For a name the suspension envs do not have.
    """
    if name in ("params", "episode_params"):
        return tuple(venv.batch.params)
    if name == "np_random":
        return venv.np_random
    shared = env_attributes(venv.config)
    shared.update(
        config=venv.config,
        render_mode=None,
        model=venv.env_class.model,
        observation_space=venv.single_observation_space,
        action_space=venv.single_action_space,
    )
    if name not in shared:
        raise AttributeError(f"the suspension envs have no shared attribute {name!r}")
    return (shared[name],) * venv.num_envs
