"""A batch of episodes: the per-env arrays of :mod:`.step_kernel` and the start of an episode.

The single env is a batch of one, the vector env a batch of N; both start episodes with
:meth:`EpisodeBatch.start` (the random draws, in the order the single env has always made them:
speed, parameter factors, road) and step them with one kernel call (:meth:`EpisodeBatch.run`).
"""

from __future__ import annotations

import os
import threading
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from .. import sim, sim_kernel
from .._validation import check_choice, reject_unknown
from ..actuator import MODE_CODES
from ..models.kernel_support import OUTPUTS
from ..rewards import TERMS
from ..road_spec import road_from_spec
from . import step_kernel
from .checks import check_speed
from .observation import preview_divisor_m
from .passive_kernel import passive_kernels_for

if TYPE_CHECKING:
    from .config import EnvConfig

__all__ = ["Episode", "EpisodeBatch", "RESET_OPTIONS", "ROAD_DTYPES", "info_columns"]

RESET_OPTIONS = ("road", "speed")
ROAD_DTYPES = ("float64", "float32")
FAILURE_TRAVEL_FACTOR = 3.0  # travel beyond this many travel limits counts as divergence
FAILURE_ACC_MPS2 = 1e4  # [m/s^2] a body acceleration beyond ~1000 g counts as divergence


def info_columns(keys: tuple[str, ...]) -> list[int]:
    """Columns of the step kernel's ``info`` rows holding the info ``keys``."""
    return [step_kernel.INFO.index(key) for key in keys]


def _kernel_config(config: EnvConfig, columns: dict[str, int]) -> np.ndarray:
    """The kernel's ``config`` vector (layout ``step_kernel.CONFIG``) of an env config."""
    act, integ, w = config.actuator, config.integrator, config.reward_weights
    if act.mode == "damper" and getattr(config.model_module, "KERNELS", None) is not None:
        raise ValueError("actuator mode 'damper' needs a shipped model (its kernels apply the "
                         "damper in place of cs); this model has kernels of its own")  # fmt: skip
    spacing = config.preview_spacing
    values = {
        "model": config.model_module.MODEL_ID,
        "h": integ.h,
        "substeps": integ.substeps,
        "time_constant_s": act.time_constant_s,
        "force_limit_n": act.command_scale,  # damper mode: [N s/m] per unit action
        "semi_active": MODE_CODES[act.mode],
        "command_offset": act.command_offset,
        "delay_steps": act.delay_steps,
        "preview": config.preview,
        "points_per_step": integ.points_per_step,
        "n_channels": len(config.channels),
        "w_failure": w.failure,
        "failure_travel_factor": FAILURE_TRAVEL_FACTOR,
        "failure_acc_mps2": FAILURE_ACC_MPS2,
        "preview_scale_m": preview_divisor_m(config.preview_signal, spacing, integ.dt),
        "contact_load": float(config.tyre_load == "contact"),
        "preview_spacing": spacing,
        "preview_chain": float(config.preview_signal == "velocity"),
        **{f"col_{name}": column for name, column in columns.items()},
    }
    values.update({f"w_{name}": getattr(w, name) for name in TERMS})
    scales = [scale for _, scale in config.channels]
    indices = [OUTPUTS.index(name) for name, _ in config.channels]
    return np.array([float(values[name]) for name in step_kernel.CONFIG] + scales + indices)


class Episode(NamedTuple):
    """A drawn episode, not yet in a batch (:meth:`EpisodeBatch.draw`)."""

    params: Any  # the model parameters (randomised)
    road: Any  # the concrete road (sampled)
    speed: float  # [m/s]
    n_steps: int  # control steps
    road_z: np.ndarray  # road height [m] and rate [m/s] on the grid, in the batch's dtype
    road_zd: np.ndarray


#: cap on the road grids of a whole batch, checked before anything is allocated (the config
#: caps one episode's: ``config.MAX_ROAD_POINTS``)
MAX_BATCH_ROAD_BYTES = 8 * 2**30


def _check_road_size(n: int, n_grid: int, itemsize: int) -> None:
    size = 2 * n * n_grid * itemsize
    if size > MAX_BATCH_ROAD_BYTES:
        raise ValueError(
            f"num_envs = {n} episodes of {n_grid} road points need {size / 2**30:.1f} GiB of "
            f"road, more than the {MAX_BATCH_ROAD_BYTES / 2**30:g} GiB allowed (fewer envs, "
            "shorter episodes or road_dtype='float32')"
        )


def _on_grid(values: np.ndarray, shape: tuple[int]) -> np.ndarray:
    """``values`` of the grid's ``shape`` (a road may give a constant; a wrong length raises)."""
    return values if values.shape == shape else np.broadcast_to(values, shape)


class EpisodeBatch:
    """Per-env arrays of ``n`` episodes of one env configuration (see :mod:`.step_kernel`).

    Parameters
    ----------
    config : EnvConfig
        The envs' configuration.
    n : int
        Number of envs.
    road_dtype : str
        ``"float64"`` (exact) or ``"float32"`` (half the memory; see the vector env docs).
    """

    def __init__(self, config: EnvConfig, n: int, road_dtype: str = "float64") -> None:
        check_choice("road_dtype", road_dtype, ROAD_DTYPES)
        self.config, self.n = config, n
        model = config.model_module
        #: the model's full state (its states and the actuator force) and the delay buffer
        self.n_full = sim_kernel.full_width(model)
        n_state = self.n_full + config.actuator.delay_steps
        #: the model's compiled ``(step_serial, step_parallel)`` (``step_kernel.kernels_for``)
        self.kernels = step_kernel.kernels_for(model)
        n_params, n_obs = config.params.packed.shape[-1], len(config.kernel_observation_names)
        columns = {"params": n_state, "action": n_state + n_params}
        columns.update({"obs": columns["action"] + 1, "info": columns["action"] + 1 + n_obs})
        n_grid = sim.road_grid_points(config.integrator, config.max_steps, config.preview_steps)
        _check_road_size(n, n_grid, np.dtype(road_dtype).itemsize)
        self.floats = np.zeros((n, columns["info"] + step_kernel.N_INFO))
        self.ints = np.zeros((n, step_kernel.N_INTS), dtype=np.int64)
        self.road = np.zeros((n, 2, n_grid), dtype=road_dtype)
        self._layout = (n_state, columns)
        self._bind_views()
        self.packed[:] = config.params.packed
        self.params: list[Any] = [config.params] * n
        self.roads: list[Any] = [None] * n
        self.speeds = np.zeros(n)
        #: Arguments of the step kernels, in order.
        self.kernel_args = (_kernel_config(config, columns), self.floats, self.ints, self.road)
        #: each env's passive divisor (``reward_normalization="passive"``, :meth:`run_passive`)
        self.passive_cost = np.ones(n)
        self.passive = config.reward_normalization == "passive"
        if self.passive:
            self._passive_kernels = passive_kernels_for(model)
            if self._passive_kernels is None:
                raise ValueError("reward_normalization='passive' needs the model's passive "
                                 "kernels (passive_serial, passive_parallel in its KERNELS)")
            self._work = (np.zeros_like(self.floats), np.zeros_like(self.ints))

    def _bind_views(self) -> None:
        """Named views of the kernel's arrays (see step_kernel)."""
        n_state, columns = self._layout
        self.state = self.floats[:, :n_state]
        self.packed = self.floats[:, n_state : columns["action"]]
        self.actions = self.floats[:, columns["action"]]
        self.obs = self.floats[:, columns["obs"] : columns["info"]]
        self.info = self.floats[:, columns["info"] :]
        self.counters = self.ints[:, step_kernel.I_STEP : step_kernel.I_N_STEPS + 1]
        self.flags = self.ints[:, step_kernel.I_FAILURE : step_kernel.I_TRUNCATED + 1]
        self.mode = self.ints[:, step_kernel.I_MODE]
        self.road_z, self.road_zd = self.road[:, 0], self.road[:, 1]

    def __setstate__(self, state: dict[str, Any]) -> None:
        # a copy or unpickled batch gets views of its own arrays, not copies of the original's
        self.__dict__.update(state)
        self._bind_views()

    def start(self, i: int, rng: np.random.Generator, options: dict[str, Any] | None) -> None:
        """Draw episode ``i`` from ``rng`` (speed, parameters, road) and mark it for the kernel.

        ``options`` may override ``road`` and ``speed`` for this episode; unknown keys raise.
        The same as ``commit(i, draw(rng, options))``.
        """
        self.commit(i, self.draw(rng, options))

    def draw(self, rng: np.random.Generator, options: dict[str, Any] | None) -> Episode:
        """Draw an episode from ``rng`` (speed, parameters, road) without touching the batch.

        Every check (options, road length) is made here, so :meth:`commit` cannot fail: the
        vector env draws all the episodes of a reset before it commits any.
        """
        config = self.config
        options = dict(options or {})
        reject_unknown("reset option", options, RESET_OPTIONS)
        road, (lo, hi) = config.road, config.speed  # checked when the config was made
        if "road" in options:
            road = road_from_spec(options["road"], "options['road']")
        if "speed" in options:
            lo, hi = check_speed(options["speed"], "options['speed']")
        speed = float(rng.uniform(lo, hi)) if hi > lo else lo
        nominal = config.params
        scaled = {k: getattr(nominal, k) * rng.uniform(*r) for k, r in config.randomize}
        params = nominal.replace(**scaled) if scaled else nominal
        integ, n_steps, preview = config.integrator, config.max_steps, config.preview_steps
        if np.isfinite(road.length_m):
            n_steps = min(n_steps, int(road.length_m / (speed * integ.dt)) - preview)
            if n_steps < 1:
                raise ValueError(
                    f"road is too short: {road.length_m} m at {speed} m/s gives no control step"
                )
        road = road.sample(rng, (n_steps + preview) * speed * integ.dt)  # this episode's
        n_points = sim.road_grid_points(integ, n_steps, preview)
        x_m = np.arange(n_points) * (0.5 * speed * integ.h)
        z, slope = road.realize(x_m, speed, rng, 2.0 * integ.h)
        # in the batch's road dtype (the rounding of the assignment into it) and grid length
        # now, to hold less and so that a road of the wrong length fails here
        dtype, shape = self.road.dtype, (n_points,)
        z = _on_grid(np.asarray(z - z[0], dtype=dtype), shape)
        zd = _on_grid(np.asarray(speed * np.asarray(slope, dtype=float), dtype=dtype), shape)
        return Episode(params, road, speed, n_steps, z, zd)

    def commit(self, i: int, episode: Episode) -> None:
        """Make ``episode`` (from :meth:`draw`) env ``i``'s and mark it for the kernel."""
        n_points = episode.road_z.shape[0]
        self.road_z[i, :n_points] = episode.road_z
        self.road_zd[i, :n_points] = episode.road_zd
        self.packed[i] = episode.params.packed
        self.counters[i, 1] = episode.n_steps
        self.params[i], self.roads[i], self.speeds[i] = episode.params, episode.road, episode.speed
        self.mode[i] = step_kernel.START

    def serial_entry(self) -> Any:
        """The serial kernel's compiled entry point for this batch's argument types, which a
        call with :attr:`kernel_args` runs without numba's type dispatch (~0.2 us of the single
        env's step); not picklable: bind it again in a copy."""
        import numba

        serial = self.kernels[0]
        if not isinstance(serial, numba.core.registry.CPUDispatcher):
            return serial
        return serial.compile(tuple(numba.typeof(a) for a in self.kernel_args))

    def run(self, parallel: bool = False) -> None:
        """One kernel call (``mode`` says what it does with each env), then ``mode`` to STEP.

        A parallel call holds the process-wide kernel lock (see :data:`_kernel_lock`).
        """
        serial, threaded = self.kernels
        if parallel:
            with _kernel_lock:
                threaded(*self.kernel_args)
        else:
            serial(*self.kernel_args)
        self.mode[:] = step_kernel.STEP

    def run_passive(self, envs: Any, parallel: bool = False) -> None:
        """:attr:`passive_cost` of the envs ``envs`` (indices), whose episodes have just
        started: the passive car's mean cost on each (:mod:`.passive_kernel`), at least the
        config's ``passive_cost_floor``."""
        idx = np.asarray(envs, dtype=np.int64)
        if not self.passive or idx.size == 0:
            return
        serial, threaded = self._passive_kernels
        args = (*self.kernel_args, *self._work, idx, self.passive_cost)
        if parallel and idx.size > 1:
            with _kernel_lock:
                threaded(*args)
        else:
            serial(*args)
        floor = self.config.passive_cost_floor
        self.passive_cost[idx] = np.maximum(self.passive_cost[idx], floor)

    def failure_reason(self, i: int) -> str:
        """Reason of env ``i``'s failure in the last step ("" if none)."""
        limit = FAILURE_TRAVEL_FACTOR * self.params[i].travel_limit_m
        return step_kernel.FAILURES[int(self.flags[i, 0])].format(limit=limit, acc=FAILURE_ACC_MPS2)


#: Held around every parallel kernel call of every episode batch: numba's ``workqueue`` layer
#: aborts the process when two threads launch parallel work at once (the vector env's docs).
_kernel_lock = threading.Lock()


def _new_kernel_lock() -> None:
    """A fresh lock in a forked child (the thread that held the parent's is not there)."""
    global _kernel_lock
    _kernel_lock = threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_new_kernel_lock)


def episode_road(batch: EpisodeBatch, i: int) -> dict[str, np.ndarray]:
    """The realised road of episode ``i`` of ``batch`` (see ``SuspensionEnv.episode_road``):
    ``time_s``, ``height_m`` and ``rate_mps`` on the simulation's road grid (half substeps), and
    ``step_velocity_mps``, the mean road velocity over each control step ``k``,
    ``(z(t[k+1]) - z(t[k])) / dt`` (what :class:`~.linear_model.LinearModel` calls ``w[k]``)."""
    integ = batch.config.integrator
    n_steps, per = int(batch.counters[i, 1]), integ.points_per_step
    n_points = n_steps * per + 1
    z = np.array(batch.road_z[i, :n_points], dtype=float)
    return {
        "time_s": np.arange(n_points) * (integ.dt / per),
        "height_m": z,
        "rate_mps": np.array(batch.road_zd[i, :n_points], dtype=float),
        "step_velocity_mps": (z[per::per] - z[:-per:per]) / integ.dt,
    }
