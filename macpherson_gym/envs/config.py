"""An env's configuration as a value: :class:`EnvConfig`, built and validated in one place.

Every option of ``gym.make`` and ``gym.make_vec`` (but the vector env's ``road_dtype`` and
``parallel``) is a field of :class:`EnvConfig`. The config is checked completely when it is
made, so nothing checkable fails later at a reset; it is frozen, compares and hashes by value,
and round-trips through plain data (:meth:`EnvConfig.to_dict`, :meth:`EnvConfig.from_dict`),
so a run folder can store it and rebuild its env (``gym.make(id, config=config)``).

Examples
--------
>>> from macpherson_gym.envs.config import EnvConfig
>>> config = EnvConfig("quarter_car", speed=20.0, actuator={"force_limit_n": 2000.0})
>>> config.speed, config.actuator.force_limit_n, config.max_steps
((20.0, 20.0), 2000.0, 1000)
>>> EnvConfig.from_dict(config.to_dict()) == config
True
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import InitVar, dataclass
from functools import cached_property
from typing import Any

import gymnasium as gym
import numpy as np

from .. import sim
from .._validation import check_choice, check_integer, check_range, reject_unknown
from ..actuator import ActuatorConfig, make_actuator
from ..models.contract import SuspensionModel
from ..rewards import RewardWeights, make_weights
from ..road_spec import road_from_spec, road_to_spec
from ..roads import check_grid
from .checks import (
    PASSIVE_COST_FLOOR,
    check_randomize,
    check_speed,
    check_training_options,
    resolve_params,
)
from .defaults import ENV_MODELS, VERSION_DEFAULTS, ModelEntry
from .observation import channels, check_preview
from .sensors import SensorFields, check_sensor_options

__all__ = [
    "EnvConfig",
    "CONFIG_VERSION",
    "MAX_ROAD_POINTS",
    "OBSERVATIONS",
    "RENDER_MODES",
    "TYRE_LOADS",
]

CONFIG_VERSION = 1  # of the layout of :meth:`EnvConfig.to_dict`
OBSERVATIONS = ("state", "sensors")
#: what ``dynamic_tyre_load_n`` (and so the handling term) is: ``"spring"`` the tyre spring's
#: change from static, ``kt x``, which goes on below -static load while the tyre is airborne
#: (the v0 envs), or ``"contact"`` the vertical force the tyre carries minus the static load,
#: never below -static load (an airborne tyre carries no load; the v1 envs)
TYRE_LOADS = ("spring", "contact")
RENDER_MODES = ("rgb_array", "human")
#: cap on the road grid of one episode, checked before anything is allocated (3600 s at
#: dt = 1 ms and 4 substeps is 28.8 M points)
MAX_ROAD_POINTS = 2**25
#: the keys of a single env's info dict before the model's extras
INFO_KEYS = (
    "body_disp_m",
    "body_acc_mps2",
    "wheel_disp_m",
    "suspension_travel_m",
    "tyre_force_n",
    "dynamic_tyre_load_n",
    "actuator_force_n",
    "road_height_m",
    "tyre_airborne",
)


#: keys a stored config may lack (added after CONFIG_VERSION 1: their defaults apply)
OPTIONAL_KEYS = ("preview_signal", "preview_spacing", "sensor_channels", "sensor_std",
                 "sensor_latency", "frame_stack", "action_scale", "reward_normalization",
                 "passive_cost_floor")  # fmt: skip


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)  # a frozen dataclass normalising its own fields


@dataclass(frozen=True)
class EnvConfig(SensorFields):
    """The configuration of a suspension env (see the env docs for what each option does).

    Fields may be given in the forms ``gym.make`` accepts (a road spec dict, a speed or a
    range, dicts of actuator settings and reward-weight overrides, a ``randomize`` mapping);
    they are stored normalised and immutable: ``params`` the model's parameter dataclass,
    ``road`` a road object, ``speed`` a ``(low, high)`` tuple [m/s], ``actuator`` an
    :class:`~macpherson_gym.actuator.ActuatorConfig`, ``reward_weights`` a
    :class:`~macpherson_gym.rewards.RewardWeights` and ``randomize`` a sorted tuple of
    ``(field, (low, high))`` factor ranges. ``preset`` names the parameters instead of
    ``params`` (not a field: it only chooses them). ``dataclasses.replace`` makes a changed,
    rechecked copy.

    Raises
    ------
    ValueError
        Naming the field and the allowed values, for anything invalid: unknown model, types,
        ranges, randomisation boxes that can draw invalid parameters, road grids beyond the
        size caps, and options that would be ignored.
    """

    model: str
    params: Any = None
    road: Any = None
    speed: Any = (10.0, 30.0)
    dt: float = 0.01
    substeps: int = 4
    duration_s: float = 10.0
    actuator: Any = None
    observation: str = "state"
    preview: int = 0
    preview_signal: str = "height"
    preview_spacing: int = 1
    sensor_noise: float = 0.0
    sensor_channels: Any = None
    sensor_std: Any = None
    sensor_latency: int = 0
    frame_stack: int = 1
    reward_weights: Any = None
    randomize: Any = ()
    render_mode: str | None = None
    info_loads: bool = False
    tyre_load: str | None = None
    env_version: int = 0
    action_scale: float = 1.0
    reward_normalization: str = "none"
    passive_cost_floor: float = PASSIVE_COST_FLOOR
    preset: InitVar[str | None] = None

    def __post_init__(self, preset: str | None) -> None:
        check_choice("model", self.model, tuple(ENV_MODELS))
        check_integer("env_version", self.env_version, 0, max(VERSION_DEFAULTS))
        entry, version = self.entry, VERSION_DEFAULTS[self.env_version]
        _set(self, "env_version", int(self.env_version))
        _set(self, "params", resolve_params(entry, preset, self.params))
        road = version["road"] if self.road is None else road_from_spec(self.road)
        _set(self, "road", road)
        _set(self, "speed", check_speed(self.speed, "speed"))
        integrator = sim.Integrator(dt=self.dt, substeps=self.substeps)
        _set(self, "dt", float(self.dt))
        _set(self, "substeps", int(self.substeps))
        check_range("duration_s", self.duration_s, self.dt, 3600.0)
        _set(self, "duration_s", float(self.duration_s))
        _set(self, "actuator", make_actuator(self.actuator))
        check_choice("observation", self.observation, OBSERVATIONS)
        check_preview(self.preview, self.preview_signal, self.preview_spacing)
        _set(self, "preview", int(self.preview))
        _set(self, "preview_spacing", int(self.preview_spacing))
        check_range("sensor_noise", self.sensor_noise, 0.0, 10.0)
        if self.sensor_noise and self.observation != "sensors":
            raise ValueError(
                "sensor_noise needs observation='sensors' (the state observation is "
                f"exact), got sensor_noise={self.sensor_noise!r}"
            )
        _set(self, "sensor_noise", float(self.sensor_noise))
        chans, std = check_sensor_options(
            self.observation, self.sensor_channels, self.sensor_std, self.sensor_latency,
            self.frame_stack, self.sensor_noise,
        )  # fmt: skip
        _set(self, "sensor_channels", chans)
        _set(self, "sensor_std", std)
        _set(self, "sensor_latency", int(self.sensor_latency))
        _set(self, "frame_stack", int(self.frame_stack))
        weights = entry.weights(self.env_version)
        _set(self, "reward_weights", make_weights(self.reward_weights, weights))
        ranges = dict(self.randomize) if self.randomize else None
        _set(self, "randomize", tuple(check_randomize(ranges, self.params).items()))
        if self.render_mode is not None:
            check_choice("render_mode", self.render_mode, RENDER_MODES)
        if not isinstance(self.info_loads, bool):
            raise ValueError(f"info_loads must be True or False, got {self.info_loads!r}")
        if self.info_loads and not entry.has_camber:
            raise ValueError("info_loads is available for McPherson-v0 only (component loads)")
        if self.tyre_load is None:
            _set(self, "tyre_load", version["tyre_load"])
        check_choice("tyre_load", self.tyre_load, TYRE_LOADS)
        floor = self.passive_cost_floor
        check_training_options(self.action_scale, self.reward_normalization, floor)
        _set(self, "action_scale", float(self.action_scale))
        _set(self, "passive_cost_floor", float(self.passive_cost_floor))
        n_grid = sim.road_grid_points(integrator, self.max_steps, self.preview_steps)
        if n_grid > MAX_ROAD_POINTS:
            raise ValueError(
                f"duration_s, dt, substeps and preview (x spacing) give a road grid of {n_grid} "
                f"points an episode, more than the {MAX_ROAD_POINTS} allowed (raise dt or shorten "
                "duration_s)"
            )
        check_grid(self.road, 0.5 * self.speed[0] * integrator.h, n_grid)

    # ------------------------------------------------------------------ derived values
    # (cached properties live in the instance's __dict__: no part of ==, hash or to_dict)
    @property
    def entry(self) -> ModelEntry:
        """The model's entry in :data:`.defaults.ENV_MODELS`."""
        return ENV_MODELS[self.model]

    @property
    def model_module(self) -> SuspensionModel:
        """The model (:class:`~macpherson_gym.models.contract.SuspensionModel`)."""
        return ENV_MODELS[self.model].module

    @cached_property
    def integrator(self) -> sim.Integrator:
        """Control period and RK4 substeps."""
        return sim.Integrator(dt=self.dt, substeps=self.substeps)

    @cached_property
    def max_steps(self) -> int:
        """Control steps of an episode on an endless road."""
        return int(round(self.duration_s / self.dt))

    @property
    def preview_steps(self) -> int:
        """The preview's horizon [control steps]: ``preview * preview_spacing``."""
        return self.preview * self.preview_spacing

    @cached_property
    def channels(self) -> tuple[tuple[str, float], ...]:
        """Observation channels ``(output name, scale)`` (:func:`.observation.channels`)."""
        force_limit = self.actuator.force_limit_n
        return channels(self.observation, self.entry.has_camber, self.params, force_limit)

    @cached_property
    def info_keys(self) -> tuple[str, ...]:
        """Keys of the physical entries of the env's info dict."""
        return INFO_KEYS + self.entry.info_extra

    @property
    def noisy(self) -> bool:
        """Sensor noise of ``sensor_noise`` is added to the kernel's observation (the sensor
        layer, when on, adds the noise itself)."""
        return self.sensor_noise > 0.0 and not self.sensor_layer

    def observation_space(self) -> gym.spaces.Box:
        """The single env's observation space."""
        return gym.spaces.Box(-np.inf, np.inf, (len(self.observation_names),), np.float32)

    def action_space(self) -> gym.spaces.Box:
        """The single env's action space (one actuator command in [-1, 1])."""
        return gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    # ------------------------------------------------------------------ plain data
    def to_dict(self) -> dict[str, Any]:
        """The config as JSON-serialisable plain data, with ``"version"``
        (:data:`CONFIG_VERSION`)."""
        params = self.params
        converted = {
            "params": {f.name: _plain(getattr(params, f.name)) for f in _init_fields(params)},
            "road": road_to_spec(self.road),
            "speed": list(self.speed),
            "actuator": dataclasses.asdict(self.actuator),
            "reward_weights": self.reward_weights.as_dict(),
            "randomize": {name: list(r) for name, r in self.randomize},
            "sensor_channels": None if self.sensor_channels is None else list(self.sensor_channels),
            "sensor_std": dict(self.sensor_std),
        }  # the other fields are plain data already
        plain = {f.name: converted.get(f.name, getattr(self, f.name)) for f in _init_fields(self)}
        return {"version": CONFIG_VERSION, **plain}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> EnvConfig:
        """The config :meth:`to_dict` wrote (checked as on construction).

        Raises
        ------
        ValueError
            On another ``version``, unknown or missing keys, or invalid values.
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"an env config must be a mapping, got {type(data).__name__}")
        if data.get("version") != CONFIG_VERSION:
            raise ValueError(
                f"env config version must be {CONFIG_VERSION}, got {data.get('version')!r}"
            )
        keys = ("version", *(f.name for f in dataclasses.fields(cls) if f.init))
        reject_unknown("env config key", data, keys)
        missing = sorted(set(keys) - set(data) - set(OPTIONAL_KEYS))
        if missing:
            raise ValueError(f"env config lacks the keys {missing}")
        values = {k: v for k, v in data.items() if k != "version"}
        check_choice("model", values["model"], tuple(ENV_MODELS))
        params = values["params"]
        if not isinstance(params, Mapping):
            raise ValueError(f"env config 'params' must be a mapping, got {params!r:.80}")
        entry = ENV_MODELS[values["model"]]
        default = entry.module.preset(entry.default_preset)
        reject_unknown("params field", params, (f.name for f in _init_fields(default)))
        values["params"] = default.replace(**params)
        if not isinstance(values["reward_weights"], Mapping):
            raise ValueError("env config 'reward_weights' must be a mapping of weights")
        values["reward_weights"] = RewardWeights(**values["reward_weights"])
        if not isinstance(values["actuator"], Mapping):
            raise ValueError("env config 'actuator' must be a mapping of actuator settings")
        values["actuator"] = ActuatorConfig(**values["actuator"])
        return cls(**values)


def _init_fields(obj: Any) -> tuple[dataclasses.Field, ...]:
    return tuple(f for f in dataclasses.fields(obj) if f.init)


def _plain(value: Any) -> Any:
    """A parameter value as a Python float (numpy scalars are not JSON-serialisable)."""
    return float(value) if isinstance(value, (float, np.floating, np.integer)) else value
