"""The Gymnasium adapter shared by both envs: options, reset, step, state access.

The physics lives in :mod:`macpherson_gym.models` and :mod:`macpherson_gym.sim`; this class only
composes them (roads, actuator, observation, reward) and does the bookkeeping of an episode.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from types import ModuleType
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from .. import sim
from .._validation import check_choice, check_range, reject_unknown
from ..actuator import applied_force, make_actuator
from ..rewards import RewardWeights, make_weights, reward_terms
from ..roads import Mix, Road
from .linear_model import LinearModel, build_linear_model
from .observation import PREVIEW_SCALE_M, channels, observation_names

__all__ = ["SuspensionEnv"]

RESET_OPTIONS = ("road", "speed")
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
FAILURE_TRAVEL_FACTOR = 3.0  # travel beyond this many travel limits counts as divergence
FAILURE_ACC_MPS2 = 1e4  # [m/s^2] a body acceleration beyond ~1000 g counts as divergence


class SuspensionEnv(gym.Env):
    """Base class: see :class:`~macpherson_gym.envs.QuarterCarEnv` for the documentation."""

    metadata: ClassVar[dict[str, Any]] = {"render_modes": [], "render_fps": 100}
    model: ClassVar[ModuleType]
    default_preset: ClassVar[str]
    default_weights: ClassVar[RewardWeights]
    has_camber: ClassVar[bool] = False
    info_extra: ClassVar[tuple[str, ...]] = ()

    def __init__(
        self,
        *,
        preset: str | None = None,
        params: Any = None,
        road: Road | None = None,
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
        **unknown: Any,
    ) -> None:
        if unknown:
            reject_unknown("env option", unknown, self._option_names())
        self.nominal_params = self._resolve_params(preset, params)
        self.road = road if road is not None else Mix()
        self._check_road(self.road, "road")
        self.speed = self._check_speed(speed, "speed")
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
        self.sensor_noise = float(sensor_noise)
        self.weights = make_weights(reward_weights, self.default_weights)
        self.randomize = self._check_randomize(randomize)
        if render_mode is not None:
            check_choice("render_mode", render_mode, self.metadata["render_modes"])
        self.render_mode = render_mode

        self._channels = channels(
            observation, self.has_camber, self.nominal_params, self.actuator.force_limit_n
        )
        self.observation_names = observation_names(
            self._channels, self.actuator.delay_steps, self.preview
        )
        n_obs = len(self.observation_names)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (n_obs,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self._scales = np.array([s for _, s in self._channels])
        self.params = self.nominal_params
        self._episode: dict[str, Any] | None = None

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

    @staticmethod
    def _check_road(road: Any, name: str) -> None:
        if not isinstance(road, Road):
            raise ValueError(f"{name} must be a road from macpherson_gym.roads, got {road!r}")

    @staticmethod
    def _check_speed(speed: Any, name: str) -> tuple[float, float]:
        lo, hi = (speed, speed) if np.isscalar(speed) else tuple(speed)
        check_range(name, lo, 0.5, 100.0)
        check_range(name, hi, lo, 100.0)
        return float(lo), float(hi)

    def _check_randomize(self, randomize: Mapping | None) -> dict[str, tuple[float, float]]:
        if not randomize:
            return {}
        names = [f.name for f in dataclasses.fields(self.nominal_params)]
        reject_unknown("randomize parameter", randomize, names)
        out = {}
        for name in sorted(randomize):
            lo, hi = randomize[name]
            check_range(f"randomize[{name!r}]", lo, 0.0, 10.0, low_open=True)
            check_range(f"randomize[{name!r}]", hi, lo, 10.0)
            out[name] = (float(lo), float(hi))
        return out

    # ------------------------------------------------------------------ episode
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        reject_unknown("reset option", options, RESET_OPTIONS)
        road = options.get("road", self.road)
        self._check_road(road, "options['road']")
        lo, hi = self._check_speed(options.get("speed", self.speed), "options['speed']")
        rng = self.np_random
        speed = float(rng.uniform(lo, hi)) if hi > lo else lo
        scaled = {k: getattr(self.nominal_params, k) * rng.uniform(*r) for k, r in self.randomize.items()}
        self.params = self.nominal_params.replace(**scaled) if scaled else self.nominal_params

        integ = self.integrator
        n_steps = self.max_steps
        if np.isfinite(road.length_m):
            n_steps = min(n_steps, int(road.length_m / (speed * integ.dt)) - self.preview)
            if n_steps < 1:
                raise ValueError(
                    f"road is too short: {road.length_m} m at {speed} m/s gives no control step"
                )
        if hasattr(road, "sample"):
            road = road.sample(rng, (n_steps + self.preview) * speed * integ.dt)
        n_points = sim.road_grid_points(integ, n_steps, self.preview)
        x_m = np.arange(n_points) * (0.5 * speed * integ.h)
        z, slope = road.realize(x_m, speed, rng, 2.0 * integ.h)
        self._episode = {
            "road": road,
            "speed": speed,
            "n_steps": n_steps,
            "road_z": np.asarray(z - z[0], dtype=float),
            "road_zd": speed * np.asarray(slope, dtype=float),
        }
        self._k = 0
        self._x = np.concatenate([self.model.equilibrium(self.params), [0.0]])
        self._buffer = np.zeros(self.actuator.delay_steps)
        out = self._outputs(self._x, 0)
        info = self._info(out)
        info["road"] = road
        info["speed_mps"] = speed
        return self._observation(out), info

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        a = self._check_action(action)
        command = a * self.actuator.force_limit_n
        if self.actuator.delay_steps:
            command, self._buffer = self._buffer[0], np.append(self._buffer[1:], a)
            command *= self.actuator.force_limit_n
        ep, k, pps = self._episode, self._k, self.integrator.points_per_step
        seg = slice(k * pps, (k + 1) * pps + 1)
        x_new = sim.step(
            self.model, self.params, self.actuator, self.integrator, self._x, command,
            ep["road_z"][seg], ep["road_zd"][seg],
        )  # fmt: skip
        ok = np.all(np.isfinite(x_new)) and np.all(self.model.valid_state(x_new[:-1], self.params))
        out = self._outputs(x_new, k + 1) if ok else None
        failure = self._failure(out)
        self._k = k + 1
        truncated = self._k >= ep["n_steps"]
        if failure:
            self._episode = None  # the episode is over: step() now needs reset()
            info = {"failure": failure, "reward_terms": {"failure": -self.weights.failure}}
            obs = self._last_obs
            return obs, -self.weights.failure, True, truncated, info
        self._x = x_new
        terms = reward_terms(
            self.weights, out["body_acc_mps2"], out["dynamic_tyre_load_n"], out["camber_deg"],
            out["suspension_travel_m"], a, out["bump_stop_penetration_m"],
            self.params.static_tyre_load_n, self.params.travel_limit_m,
        )  # fmt: skip
        info = self._info(out)
        info["reward_terms"] = {name: -float(v) for name, v in terms.items()}
        reward = float(sum(info["reward_terms"].values()))
        return self._observation(out), reward, False, truncated, info

    def _check_action(self, action) -> float:
        a = np.asarray(action, dtype=float)
        if a.size != 1:
            raise ValueError(f"action must have shape (1,), got shape {a.shape}")
        value = float(a.reshape(-1)[0])
        if not np.isfinite(value):
            raise ValueError(f"action must be finite, got {value!r}")
        return min(max(value, -1.0), 1.0)

    def _outputs(self, x, k: int) -> dict:
        ep, i = self._episode, k * self.integrator.points_per_step
        z, zd = ep["road_z"][i], ep["road_zd"][i]
        q = x[:-1]
        force = applied_force(
            x[-1], self.model.strut_rate(q, self.params), self.actuator.mode == "semi_active"
        )
        out = self.model.outputs(q, force, z, zd, self.params)
        out["actuator_force_n"] = force
        out["road_height_m"] = z
        out["_grid_index"] = i
        return out

    def _failure(self, out) -> str:
        if out is None:
            return "non-finite state, or state outside the model's valid range"
        if not all(np.all(np.isfinite(out[key])) for key in INFO_KEYS):
            return "non-finite output"
        limit = FAILURE_TRAVEL_FACTOR * self.params.travel_limit_m
        if np.any(np.abs(out["suspension_travel_m"]) > limit):
            return f"suspension travel beyond {limit:g} m"
        if np.any(np.abs(out["body_acc_mps2"]) > FAILURE_ACC_MPS2):
            return f"body acceleration beyond {FAILURE_ACC_MPS2:g} m/s^2"
        return ""

    def _observation(self, out) -> np.ndarray:
        values = [out[name] for name, _ in self._channels]
        obs = np.asarray(values, dtype=float) / self._scales
        if self.sensor_noise and self.observation_mode == "sensors":
            obs = obs + self.sensor_noise * self.np_random.standard_normal(obs.shape)
        parts = [obs, self._buffer]
        if self.preview:
            pps, i = self.integrator.points_per_step, out["_grid_index"]
            ahead = self._episode["road_z"][i + pps : i + (self.preview + 1) * pps : pps]
            parts.append((ahead - out["road_height_m"]) / PREVIEW_SCALE_M)
        self._last_obs = np.concatenate(parts).astype(np.float32)
        return self._last_obs

    def _info(self, out) -> dict:
        keys = INFO_KEYS + self.info_extra
        return {key: float(out[key]) for key in keys}

    # ------------------------------------------------------------------ state access
    def get_state(self) -> dict[str, Any]:
        """Copy of the simulation state within the current episode (for MPC, search, tests)."""
        if self._episode is None:
            raise RuntimeError("call reset() before get_state()")
        return {"x": self._x.copy(), "delay_buffer": self._buffer.copy(), "step": self._k}

    def set_state(self, state: Mapping[str, Any]) -> None:
        """Restore a state from :meth:`get_state` (same episode: the road is kept)."""
        if self._episode is None:
            raise RuntimeError("call reset() before set_state()")
        reject_unknown("state key", state, ("x", "delay_buffer", "step"))
        x = np.asarray(state["x"], dtype=float)
        if x.shape != self._x.shape or not np.all(np.isfinite(x)):
            raise ValueError(f"state['x'] must be finite with shape {self._x.shape}")
        buf = np.asarray(state["delay_buffer"], dtype=float)
        if buf.shape != self._buffer.shape:
            raise ValueError(f"state['delay_buffer'] must have shape {self._buffer.shape}")
        step = int(state["step"])
        check_range("state['step']", step, 0, self._episode["n_steps"] - 1)
        self._x, self._buffer, self._k = x.copy(), buf.copy(), step

    def linear_model(self) -> LinearModel:
        """Linearisation of exactly what is simulated (see :class:`LinearModel`)."""
        return build_linear_model(
            self.model, self.params, self.actuator, self.integrator, self.weights,
            self._channels, self.has_camber,
        )  # fmt: skip
