"""The Gymnasium adapter shared by both envs: options, reset, step, state access.

The physics lives in :mod:`macpherson_gym.models` and :mod:`macpherson_gym.sim`; this class only
composes them (roads, actuator, observation, reward) and does the bookkeeping of an episode. The
env is a batch of one (:class:`.episode.EpisodeBatch`): ``reset`` draws the episode and ``step``
makes one call of the compiled step kernel (:mod:`.step_kernel`), the same the vector env makes
for N envs, which computes actuator, RK4, outputs, failure check, observation and reward.
"""

from __future__ import annotations

import dataclasses
import operator
from collections.abc import Mapping
from functools import partial
from typing import TYPE_CHECKING, Any, ClassVar

import gymnasium as gym
import numpy as np

from .._validation import check_range, reject_unknown
from ..actuator import MODE_CODES, ActuatorConfig
from ..models.contract import SuspensionModel
from ..models.kernel_support import OUTPUTS
from ..models.model_kernel import evaluate_model_rows
from ..rewards import TERMS, RewardWeights
from ..roads import Road
from ..sim import Integrator
from .attributes import env_attributes
from .checks import check_action, check_scaled_action
from .config import RENDER_MODES, EnvConfig
from .defaults import ENV_MODELS
from .episode import EpisodeBatch, info_columns
from .sensors import SensorLayer
from .step_kernel import I_FAILURE, I_TRUNCATED, PAST_END, STEP, TERM_COLUMNS

if TYPE_CHECKING:
    from ..render import Viewer
    from .linear_model import LinearModel

__all__ = ["SuspensionEnv", "env_attributes"]


class SuspensionEnv(gym.Env):
    """Base class: see :class:`~macpherson_gym.envs.QuarterCarEnv` for the documentation.

    Built from the ``gym.make`` options (checked by :class:`~.config.EnvConfig`), or from a
    ready config alone: ``gym.make(id, config=config)``. ``config`` is the whole
    configuration; the attributes of :func:`env_attributes` restate its fields. ``batch`` is
    the episode's :class:`~.episode.EpisodeBatch` (a batch of one: the kernel's arrays, for
    profiling and tools; writing to it changes the episode).
    """

    _viewer: Viewer | None  # set by the first render() in "human" mode
    config: EnvConfig
    params: Any  # the current episode's model parameters (randomised)
    # shortcuts to the config's fields (env_attributes)
    nominal_params: Any
    road: Road
    speed: tuple[float, float]
    integrator: Integrator
    duration_s: float
    max_steps: int
    actuator: ActuatorConfig
    observation_mode: str
    observation_names: tuple[str, ...]
    preview: int
    sensor_noise: float
    weights: RewardWeights
    randomize: dict[str, tuple[float, float]]
    info_loads: bool
    metadata: dict[str, Any] = {"render_modes": list(RENDER_MODES), "render_fps": 100}
    #: the model's name in :data:`.defaults.ENV_MODELS`; a subclass sets it, and the
    #: attributes below are set from the model's entry there
    model_name: ClassVar[str]
    model: ClassVar[SuspensionModel]  # the model contract (models.contract)
    default_preset: ClassVar[str]
    default_weights: ClassVar[RewardWeights]
    has_camber: ClassVar[bool]
    info_extra: ClassVar[tuple[str, ...]]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        entry = ENV_MODELS[cls.model_name]
        cls.model, cls.default_preset = entry.module, entry.default_preset
        cls.default_weights = entry.default_weights
        cls.has_camber, cls.info_extra = entry.has_camber, entry.info_extra

    def __init__(self, config: EnvConfig | None = None, **options: Any) -> None:
        self.config = config = self.make_config(config, **options)
        self.__dict__.update(env_attributes(config))
        self.render_mode = config.render_mode
        self.observation_space = config.observation_space()
        self.action_space = config.action_space()
        self.params = config.params
        self.batch = EpisodeBatch(config, 1)
        self._bind_rows()
        self._info_keys = config.info_keys
        self._pick_info = operator.itemgetter(*info_columns(self._info_keys))
        self._noisy, self._n_channels = config.noisy, len(config.channels)
        layer = SensorLayer(config, 1)  # the sensor options (.sensors)
        self._sensors = layer if layer.active else None
        scale = np.float32(config.action_scale)  # the training options (action, reward scale)
        scaled = partial(check_scaled_action, scale=scale)
        self._check_action = check_action if scale == 1 else scaled
        self._passive = self.batch.passive
        self._active = False  # an episode is running (reset done, no failure since)
        self._last_obs = np.zeros(self.observation_space.shape, np.float32)

    @classmethod
    def make_config(cls, config: EnvConfig | None = None, **options: Any) -> EnvConfig:
        """The config of ``cls(config, **options)``: ``config`` itself, or one built from
        the options (:class:`~.config.EnvConfig`'s fields, and ``preset``, but ``model``)."""
        if config is None:
            reject_unknown("env option", options, cls.option_names())
            return EnvConfig(cls.model_name, **options)
        if options:
            raise ValueError(
                f"give config or options, not both (got config and {sorted(options)}); "
                "dataclasses.replace(config, ...) changes a config"
            )
        if not isinstance(config, EnvConfig):
            raise ValueError(f"config must be an EnvConfig, got {type(config).__name__}")
        if config.model != cls.model_name:
            raise ValueError(
                f"config.model must be {cls.model_name!r} for {cls.__name__}, got {config.model!r}"
            )
        return config

    @staticmethod
    def option_names() -> tuple[str, ...]:
        """The names of the env options (``gym.make`` keyword arguments but ``config``)."""
        return ("preset", *(f.name for f in dataclasses.fields(EnvConfig) if f.name != "model"))

    def _bind_rows(self) -> None:
        # this env's rows of the kernel's arrays (views), bound once for a lean step()
        self._kernel_args, self._step = self.batch.kernel_args, self.batch.serial_entry()
        self._actions, self._ints_row = self.batch.actions, self.batch.ints[0]
        self._info_row, self._obs_row = self.batch.info[0], self.batch.obs[0]

    def __getstate__(self) -> dict[str, Any]:
        # copy.deepcopy and pickle: the compiled entry point is bound again, not copied
        state = self.__dict__.copy()
        del state["_step"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        # copy.deepcopy and pickle: rebind the row views to the copy's own arrays
        self.__dict__.update(state)
        self._bind_rows()

    # ------------------------------------------------------------------ episode
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        batch = self.batch
        batch.start(0, self.np_random, options)
        self.params = batch.params[0]
        self._step(*self._kernel_args)
        batch.mode[0] = STEP
        self._active = True
        if self._sensors is not None:
            self._sensors.start(batch, [0], (self.np_random,))
        info = self._info(self._info_row.tolist())
        info["road"] = batch.roads[0]
        info["speed_mps"] = float(batch.speeds[0])
        if self._passive:
            batch.run_passive([0])
            info["passive_cost"] = float(batch.passive_cost[0])
        return self._observation(), info

    def step(self, action):
        if not self._active:
            raise RuntimeError("call reset() before step()")
        self._actions[0] = self._check_action(action)
        self._step(*self._kernel_args)
        counts = self._ints_row.tolist()
        truncated = bool(counts[I_TRUNCATED])
        if counts[I_FAILURE] == PAST_END:
            raise RuntimeError("the episode is over (truncated): call reset() before step()")
        if counts[I_FAILURE]:
            self._active = False  # the episode is over: step() now needs reset()
            penalty = -self.weights.failure
            info = {"failure": self.batch.failure_reason(0), "reward_terms": {"failure": penalty}}
            reward = self._relative(penalty, info) if self._passive else penalty
            return self._last_obs, reward, True, truncated, info
        values = self._info_row.tolist()  # (zips of lengths fixed by the config: not strict)
        info = dict(zip(self._info_keys, self._pick_info(values)))  # noqa: B905
        info["reward_terms"] = dict(zip(TERMS, values[TERM_COLUMNS]))  # noqa: B905
        if self.info_loads:  # component loads (McPherson), imported only when asked for
            from ..models.mcpherson_loads import env_loads

            info.update(env_loads(self))
        if self._sensors is not None:
            self._sensors.step(self.batch, [0], (self.np_random,))
        reward = self._relative(values[0], info) if self._passive else values[0]
        return self._observation(), reward, False, truncated, info

    def _relative(self, reward: float, info: dict[str, Any]) -> float:
        """``reward`` divided by the passive car's cost (``reward_normalization="passive"``),
        which ``info`` gets too."""
        info["passive_cost"] = cost = float(self.batch.passive_cost[0])
        return reward / cost

    def _info(self, values: list[float]) -> dict[str, Any]:
        """Info dict from a kernel ``info`` row (as a list)."""
        return dict(zip(self._info_keys, self._pick_info(values), strict=True))

    def _observation(self) -> np.ndarray:
        """The observation the last kernel call wrote, plus sensor noise, as float32 (or the
        sensor layer's)."""
        if self._sensors is not None:
            self._last_obs = self._sensors.obs[0].astype(np.float32)
            return self._last_obs
        obs = self._obs_row
        if self._noisy:
            n_ch = self._n_channels
            obs[:n_ch] += self.sensor_noise * self.np_random.standard_normal(n_ch)
        self._last_obs = obs.astype(np.float32)
        return self._last_obs

    def outputs(self, x, k: int) -> dict:
        """Every output (``kernel_support.OUTPUTS``) and the road height of full state ``x`` at
        control step ``k`` of the current episode (the kernel's values, for tests and tools)."""
        i = k * self.integrator.points_per_step
        z, zd = float(self.batch.road_z[0, i]), float(self.batch.road_zd[0, i])
        semi = MODE_CODES[self.actuator.mode]
        x = np.asarray(x, dtype=float)
        rows = evaluate_model_rows(self.model, self.params.packed, x[:-1], x[-1], z, zd, semi)
        n = self.model.N_STATE  # the derivative comes first
        out = {name: float(rows[n + j]) for j, name in enumerate(OUTPUTS)}
        if self.config.tyre_load == "contact":  # as the step kernel reports it
            out["dynamic_tyre_load_n"] = out["tyre_force_n"] - float(self.params.static_tyre_load_n)
        out["road_height_m"] = z
        return out

    @property
    def _k(self) -> int:
        """Control steps taken in the current episode."""
        return int(self.batch.counters[0, 0])

    # ------------------------------------------------------------------ state access
    def get_state(self) -> dict[str, Any]:
        """Copy of the simulation state within the current episode (for MPC, search, tests)."""
        if not self._active:
            raise RuntimeError("call reset() before get_state()")
        state, n_full = self.batch.state[0], self.batch.n_full
        return {"x": state[:n_full].copy(), "delay_buffer": state[n_full:].copy(), "step": self._k}

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore a state from :meth:`get_state` (same episode: the road is kept)."""
        if not self._active:
            raise RuntimeError("call reset() before set_state()")
        reject_unknown("state key", state, ("x", "delay_buffer", "step"))
        row, counters, n_full = self.batch.state[0], self.batch.counters[0], self.batch.n_full
        x = np.asarray(state["x"], dtype=float)
        if x.shape != (n_full,) or not np.all(np.isfinite(x)):
            raise ValueError(f"state['x'] must be finite with shape ({n_full},)")
        buf = np.asarray(state["delay_buffer"], dtype=float)
        if buf.shape != row[n_full:].shape:
            raise ValueError(f"state['delay_buffer'] must have shape {row[n_full:].shape}")
        step = int(state["step"])
        check_range("state['step']", step, 0, int(counters[1]) - 1)
        row[:n_full], row[n_full:], counters[0] = x, buf, step

    # ------------------------------------------------------------------ rendering
    def render(self) -> np.ndarray | None:
        """Front view of the mechanism and the road ahead (``rgb_array``: an RGB uint8 array)."""
        if self.render_mode is None:
            return None
        if not self._active and getattr(self, "_renderer", None) is None and self._k == 0:
            raise RuntimeError("call reset() before render()")
        from ..render import Renderer, Viewer, road_window

        if getattr(self, "_renderer", None) is None:
            self._renderer = Renderer(self.model.__name__.rsplit(".", 1)[-1])
        i = self._k * self.integrator.points_per_step
        road_z = self.batch.road_z[0]
        spacing = 0.5 * float(self.batch.speeds[0]) * self.integrator.h
        rgb = self._renderer.frame(
            self.params,
            self.get_state()["x"],
            float(road_z[i]),
            road_window(road_z, spacing, i),
            time_s=self._k * self.integrator.dt,
        )
        if self.render_mode == "human":
            viewer = getattr(self, "_viewer", None)
            if viewer is None:
                viewer = self._viewer = Viewer(self.metadata["render_fps"])
            viewer.show(rgb)
            return None
        return rgb

    def close(self) -> None:
        viewer: Viewer | None = getattr(self, "_viewer", None)
        if viewer is not None:
            viewer.close()
            self._viewer = None
        super().close()

    @property
    def episode_params(self) -> Any:
        """The episode's parameters (frozen; nominal before a reset and without ``randomize``),
        never in the observation: for oracle baselines and analysis."""
        return self.params

    def episode_road(self) -> dict[str, np.ndarray]:
        """The episode's realised road, whole (:func:`.episode.episode_road`), for references
        such as ``clairvoyant`` and tools: a controller that reads it sees the future."""
        from .episode import episode_road

        return episode_road(self.batch, 0)

    def linear_model(self, episode: bool = False) -> LinearModel:
        """Linearisation of exactly what is simulated (:class:`LinearModel`) for the nominal
        car (``config.params``), or with ``episode=True`` for :attr:`episode_params`."""
        from .linear_model import build_linear_model  # scipy only when asked for (import time)

        return build_linear_model(self.config, self.params if episode else None)
