"""The Gymnasium adapter shared by both envs: options, reset, step, state access.

The physics lives in :mod:`macpherson_gym.models` and :mod:`macpherson_gym.sim`; this class only
composes them (roads, actuator, observation, reward) and does the bookkeeping of an episode. The
env is a batch of one (:class:`.episode.EpisodeBatch`): ``reset`` draws the episode and ``step``
makes one call of the compiled step kernel (:mod:`.step_kernel`), the same the vector env makes
for N envs, which computes actuator, RK4, outputs, failure check, observation and reward.
"""

from __future__ import annotations

import operator
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import gymnasium as gym
import numpy as np

from .. import sim
from .._validation import check_choice, check_range, reject_unknown
from ..actuator import make_actuator
from ..models.contract import SuspensionModel
from ..models.kernel_support import OUTPUTS
from ..models.model_kernel import ROW_OUTPUTS, evaluate_rows
from ..rewards import TERMS, RewardWeights, make_weights
from ..road_spec import road_from_spec
from ..roads import Mix, Road, check_grid
from ..sim_kernel import N_FULL
from .checks import check_action, check_randomize, check_speed
from .episode import FAILURE_ACC_MPS2, FAILURE_TRAVEL_FACTOR, RESET_OPTIONS, EpisodeBatch
from .observation import channels, observation_names
from .step_kernel import I_FAILURE, I_TRUNCATED, INFO, PAST_END, STEP, TERM_COLUMNS, step_serial

if TYPE_CHECKING:
    from ..render import Viewer
    from .linear_model import LinearModel

__all__ = [
    "SuspensionEnv",
    "INFO_KEYS",
    "info_indices",
    "RESET_OPTIONS",  # re-exported from .episode
    "FAILURE_TRAVEL_FACTOR",
    "FAILURE_ACC_MPS2",
]
INFO_KEYS = (
    "body_disp_m",
    "body_acc_mps2",
    "wheel_disp_m",
    "suspension_travel_m",
    "tyre_force_n",
    "dynamic_tyre_load_n",
    "actuator_force_n",
    "road_height_m",
)


def info_indices(keys: tuple[str, ...]) -> list[int]:
    """Columns of the step kernel's ``info`` rows holding the info ``keys``."""
    return [INFO.index(key) for key in keys]


class SuspensionEnv(gym.Env):
    """Base class: see :class:`~macpherson_gym.envs.QuarterCarEnv` for the documentation."""

    _viewer: Viewer | None  # set by the first render() in "human" mode
    metadata: dict[str, Any] = {"render_modes": ["rgb_array", "human"], "render_fps": 100}
    model: ClassVar[SuspensionModel]  # the model contract (models.contract)
    default_preset: ClassVar[str]
    default_weights: ClassVar[RewardWeights]
    has_camber: ClassVar[bool] = False
    info_extra: ClassVar[tuple[str, ...]] = ()

    def __init__(
        self,
        *,
        preset: str | None = None,
        params: Any = None,
        road: Road | Mapping[str, Any] | None = None,
        speed: float | tuple[float, float] = (10.0, 30.0),
        dt: float = 0.01,
        substeps: int = 4,
        duration_s: float = 10.0,
        actuator: Any = None,
        observation: str = "state",
        preview: int = 0,
        sensor_noise: float = 0.0,
        reward_weights: Any = None,
        randomize: Mapping[str, tuple[float, float]] | None = None,
        render_mode: str | None = None,
        info_loads: bool = False,
        **unknown: Any,
    ) -> None:
        if unknown:
            reject_unknown("env option", unknown, self._option_names())
        self.nominal_params = self._resolve_params(preset, params)
        self.road = road_from_spec(road) if road is not None else Mix()
        self.speed = check_speed(speed, "speed")
        self.integrator = sim.Integrator(dt=dt, substeps=substeps)
        check_range("duration_s", duration_s, dt, 3600.0)
        self.duration_s = float(duration_s)
        self.max_steps = int(round(duration_s / dt))
        self.actuator = make_actuator(actuator)
        check_choice("observation", observation, ("state", "sensors"))
        self.observation_mode = observation
        if not isinstance(preview, (int, np.integer)) or isinstance(preview, bool):
            raise ValueError(f"preview must be an integer in [0, 1000], got {preview!r}")
        check_range("preview", preview, 0, 1000)
        self.preview = int(preview)
        check_range("sensor_noise", sensor_noise, 0.0, 10.0)
        if sensor_noise and observation != "sensors":
            raise ValueError("sensor_noise needs observation='sensors' (the state observation is "
                             f"exact), got sensor_noise={sensor_noise!r}")  # fmt: skip
        self.sensor_noise = float(sensor_noise)
        self.weights = make_weights(reward_weights, self.default_weights)
        self.randomize = check_randomize(randomize, self.nominal_params)
        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode
        if not isinstance(info_loads, bool):
            raise ValueError(f"info_loads must be True or False, got {info_loads!r}")
        if info_loads and not self.has_camber:
            raise ValueError("info_loads is available for McPherson-v0 only (component loads)")
        self.info_loads = info_loads

        self._channels = channels(
            observation, self.has_camber, self.nominal_params, self.actuator.force_limit_n
        )
        self.observation_names = observation_names(
            self._channels, self.actuator.delay_steps, self.preview
        )
        n_obs = len(self.observation_names)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.params = self.nominal_params
        self._batch = EpisodeBatch(self, 1)
        n_grid = self._batch.road.shape[-1]  # the slowest speed gives the finest road grid
        check_grid(self.road, 0.5 * self.speed[0] * self.integrator.h, n_grid)
        self._bind_rows()
        self._info_keys = INFO_KEYS + self.info_extra
        self._pick_info = operator.itemgetter(*info_indices(self._info_keys))
        self._noisy = bool(self.sensor_noise) and observation == "sensors"
        self._active = False  # an episode is running (reset done, no failure since)
        self._last_obs = np.zeros(n_obs, np.float32)

    def _bind_rows(self) -> None:
        # this env's rows of the kernel's arrays (views), bound once for a lean step()
        self._kernel_args = self._batch.kernel_args
        self._actions, self._ints_row = self._batch.actions, self._batch.ints[0]
        self._info_row, self._obs_row = self._batch.info[0], self._batch.obs[0]

    def __setstate__(self, state: dict[str, Any]) -> None:
        # copy.deepcopy and pickle: rebind the row views to the copy's own arrays
        self.__dict__.update(state)
        self._bind_rows()

    # ------------------------------------------------------------------ configuration
    @classmethod
    def _option_names(cls) -> tuple[str, ...]:
        import inspect

        sig = inspect.signature(SuspensionEnv.__init__)
        return tuple(n for n, p in sig.parameters.items() if p.kind == p.KEYWORD_ONLY)

    def _resolve_params(self, preset: str | None, params: Any) -> Any:
        if preset is not None and params is not None:
            raise ValueError("give either preset or params, not both")
        if params is None:
            return self.model.preset(preset or self.default_preset)
        expected = type(self.model.preset(self.default_preset))
        if not isinstance(params, expected):
            raise ValueError(f"params must be a {expected.__name__}, got {type(params).__name__}")
        return params

    # ------------------------------------------------------------------ episode
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        batch = self._batch
        batch.start(0, self.np_random, options)
        self.params = batch.params[0]
        step_serial(*self._kernel_args)
        batch.mode[0] = STEP
        self._active = True
        info = self._info(self._info_row.tolist())
        info["road"] = batch.roads[0]
        info["speed_mps"] = float(batch.speeds[0])
        return self._observation(), info

    def step(self, action):
        if not self._active:
            raise RuntimeError("call reset() before step()")
        self._actions[0] = check_action(action)
        step_serial(*self._kernel_args)
        counts = self._ints_row.tolist()
        truncated = bool(counts[I_TRUNCATED])
        if counts[I_FAILURE] == PAST_END:
            raise RuntimeError("the episode is over (truncated): call reset() before step()")
        if counts[I_FAILURE]:
            self._active = False  # the episode is over: step() now needs reset()
            penalty = -self.weights.failure
            info = {"failure": self._batch.failure_reason(0), "reward_terms": {"failure": penalty}}
            return self._last_obs, penalty, True, truncated, info
        values = self._info_row.tolist()
        info = self._info(values)
        info["reward_terms"] = dict(zip(TERMS, values[TERM_COLUMNS], strict=True))
        if self.info_loads:
            info.update(self._loads())
        return self._observation(), values[0], False, truncated, info

    def _loads(self) -> dict[str, float]:
        """Component loads of the McPherson linkage now (asked for with ``info_loads=True``)."""
        from ..models.mcpherson_loads import component_loads

        x = self.get_state()["x"]
        out = self._outputs(x, self._k)
        i = self._k * self.integrator.points_per_step
        zd = float(self._batch.road_zd[0, i])
        loads = component_loads(x[:-1], out["actuator_force_n"], out["road_height_m"], zd,
                                self.params)  # fmt: skip
        return {k: float(v) for k, v in loads.items()}

    def _info(self, values: list[float]) -> dict[str, Any]:
        """Info dict from a kernel ``info`` row (as a list)."""
        return dict(zip(self._info_keys, self._pick_info(values), strict=True))

    def _observation(self) -> np.ndarray:
        """The observation the last kernel call wrote, plus sensor noise, as float32."""
        obs = self._obs_row
        if self._noisy:
            n_ch = len(self._channels)
            obs[:n_ch] += self.sensor_noise * self.np_random.standard_normal(n_ch)
        self._last_obs = obs.astype(np.float32)
        return self._last_obs

    def _outputs(self, x, k: int) -> dict:
        """Every output (``kernel_support.OUTPUTS``) and the road height of full state ``x`` at
        control step ``k`` of the current episode (the kernel's values, for tests and tools)."""
        i = k * self.integrator.points_per_step
        z, zd = float(self._batch.road_z[0, i]), float(self._batch.road_zd[0, i])
        semi = self.actuator.mode == "semi_active"
        x = np.asarray(x, dtype=float)
        rows = evaluate_rows(self.model.MODEL_ID, self.params.packed, x[:-1], x[-1], z, zd, semi)
        out = {name: float(rows[ROW_OUTPUTS + j]) for j, name in enumerate(OUTPUTS)}
        out["road_height_m"] = z
        return out

    @property
    def _k(self) -> int:
        """Control steps taken in the current episode."""
        return int(self._batch.counters[0, 0])

    # ------------------------------------------------------------------ state access
    def get_state(self) -> dict[str, Any]:
        """Copy of the simulation state within the current episode (for MPC, search, tests)."""
        if not self._active:
            raise RuntimeError("call reset() before get_state()")
        state = self._batch.state[0]
        return {"x": state[:N_FULL].copy(), "delay_buffer": state[N_FULL:].copy(), "step": self._k}

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore a state from :meth:`get_state` (same episode: the road is kept)."""
        if not self._active:
            raise RuntimeError("call reset() before set_state()")
        reject_unknown("state key", state, ("x", "delay_buffer", "step"))
        row, counters = self._batch.state[0], self._batch.counters[0]
        x = np.asarray(state["x"], dtype=float)
        if x.shape != (N_FULL,) or not np.all(np.isfinite(x)):
            raise ValueError(f"state['x'] must be finite with shape ({N_FULL},)")
        buf = np.asarray(state["delay_buffer"], dtype=float)
        if buf.shape != row[N_FULL:].shape:
            raise ValueError(f"state['delay_buffer'] must have shape {row[N_FULL:].shape}")
        step = int(state["step"])
        check_range("state['step']", step, 0, int(counters[1]) - 1)
        row[:N_FULL], row[N_FULL:], counters[0] = x, buf, step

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
        road_z = self._batch.road_z[0]
        spacing = 0.5 * float(self._batch.speeds[0]) * self.integrator.h
        rgb = self._renderer.frame(self.params, self.get_state()["x"], float(road_z[i]),
                                   road_window(road_z, spacing, i),
                                   time_s=self._k * self.integrator.dt)  # fmt: skip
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

    def linear_model(self) -> LinearModel:
        """Linearisation of exactly what is simulated (see :class:`LinearModel`)."""
        from .linear_model import build_linear_model  # scipy only when asked for (import time)

        return build_linear_model(
            self.model, self.params, self.actuator, self.integrator, self.weights,
            self._channels, self.has_camber,
        )  # fmt: skip
