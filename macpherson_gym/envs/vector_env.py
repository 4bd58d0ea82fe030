"""Native batched vector envs: ``gym.make_vec(id, num_envs=N)`` for both suspension envs.

A :class:`SuspensionVectorEnv` is N independent episodes of one env configuration, stepped by
one call of the compiled step kernel per batch step (:mod:`.step_kernel`, the kernel the single
env calls with N = 1), which also computes observations, rewards, failure checks and the starts
of the episodes that autoreset. Python only draws the new episodes' randomness (each env has its
own generator), realises their roads and builds the ``info`` arrays.

It behaves exactly as ``SyncVectorEnv`` over N single envs does, bit for bit (the tests check it):

- autoreset mode ``NEXT_STEP`` (``metadata["autoreset_mode"]``): the step after an env terminates
  or truncates starts its next episode and returns that episode's first observation, reward 0
  and ``terminated = truncated = False``; its action is ignored;
- truncation at the end of each episode (``duration_s``, or a finite road) happens inside;
- ``reset(seed=s)`` seeds env ``i`` with ``s + i`` (a list gives one seed per env; None keeps the
  generators), ``options`` apply to every env and ``options["reset_mask"]`` restricts the reset;
- episode starts are all or nothing: every new episode of a reset (or of a step's autoresets) is
  drawn and checked before any is committed, so a reset that raises for one env (a bad seed or
  option, a road that cannot be realised) changes no env, generators included;
- ``infos`` are dicts of arrays with a boolean mask ``"_<key>"`` per key, as ``SyncVectorEnv``
  builds them from the single envs' infos (``reward_terms`` a nested dict of the same form;
  ``failure``, ``road`` as object arrays).

Threads: from :data:`PARALLEL_MIN_ENVS` envs (or with ``parallel=True``) the kernel runs on numba's
threads. Unless ``NUMBA_THREADING_LAYER`` says otherwise, the vector env then selects numba's
``workqueue`` layer, whose idle threads sleep: OpenMP's spinning threads make every batch step wait
for a time slice when another process or torch's own threads share the cores (the README's Speed
section has the figures). That layer aborts the process when two Python threads launch parallel
work at once, so every parallel kernel call of every vector env holds one process-wide lock: vector
envs may be stepped from several threads (their kernel calls take turns; each uses all of numba's
threads anyway), with the same numbers.

Copies: ``copy.deepcopy`` and ``pickle`` give an independent vector env that continues exactly as
the original would (the threads that draw episodes are not copied; the copy starts its own).

Configuration: ``config`` is the :class:`~.config.EnvConfig` the options make, equal to the
single env's for the same options; ``batch`` the :class:`~.episode.EpisodeBatch` (the kernel's
arrays, for profiling and tools); ``starts`` the :class:`~.vector_starts.EpisodeStarts` (the
envs' generators and the draws of their episodes).

Options: those of the single env (same names and validation), plus ``road_dtype``:
``"float64"`` (default) stores the realised roads exactly; ``"float32"`` halves their memory
(``n_steps * 2 * substeps + 1`` points per env and array: 128 KB per env in float64 at the
defaults, 1.05 GB at N = 8192) at a relative rounding of the road input of 6e-8 (float32's; its
effect on observations and rewards is bounded by the tests and given in the README), and
``parallel`` (None: threads from :data:`PARALLEL_MIN_ENVS` envs, where they start to pay; the
attribute ``parallel`` says which).
Being all or nothing, episode starts hold the new roads until they commit them: when all N envs
start at once, up to the road memory again for that moment.
Many episodes starting at once (from :data:`.vector_starts.THREADED_STARTS_MIN`) are drawn on
threads too: their road synthesis (numpy FFTs) is most of the cost of an autoreset, and each env
has its own generator and rows, so no number changes.

Examples
--------
>>> import gymnasium as gym, numpy as np, macpherson_gym
>>> envs = gym.make_vec("macpherson_gym/QuarterCar-v0", num_envs=4)
>>> obs, info = envs.reset(seed=0)
>>> obs.shape, info["speed_mps"].shape
((4, 5), (4,))
>>> obs, rewards, terminated, truncated, info = envs.step(np.zeros((4, 1), np.float32))
>>> rewards.shape, bool(terminated.any()), sorted(info["reward_terms"])[:2]
((4,), False, ['_bump_stop', '_camber'])
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, ClassVar

import numba
import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .._validation import check_integer
from .attributes import vector_attribute
from .checks import check_actions, scale_actions
from .episode import EpisodeBatch, info_columns
from .mcpherson import McPhersonEnv
from .quarter_car import QuarterCarEnv
from .sensors import SensorLayer
from .step_kernel import SKIP
from .suspension_env import SuspensionEnv
from .vector_infos import sync_infos
from .vector_starts import EpisodeStarts

if TYPE_CHECKING:
    from .linear_model import LinearModel

__all__ = ["SuspensionVectorEnv", "McPhersonVectorEnv", "QuarterCarVectorEnv"]

PARALLEL_MIN_ENVS = 256  # from this batch size the kernel runs on all threads by default
_NUMBA_CONFIG: Any = numba.config  # its settings are attributes set at import: no type knows them


class SuspensionVectorEnv(VectorEnv):
    """N envs of one configuration in one batch (see the module docstring)."""

    metadata: dict[str, Any] = {
        "render_modes": [],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    env_class: ClassVar[type[SuspensionEnv]]

    def __init__(
        self,
        num_envs: int = 1,
        *,
        road_dtype: str = "float64",
        parallel: bool | None = None,
        **options: Any,
    ) -> None:
        check_integer("num_envs", num_envs, 1, 10_000_000)
        self.num_envs = int(num_envs)
        #: The configuration, as the single env's (``gym.make`` with the same options).
        self.config = config = self.env_class.make_config(**options)
        if config.info_loads:
            raise ValueError(
                "info_loads is available in the single env only (the vector env's "
                "infos hold no component loads); use gym.make"
            )
        if config.render_mode is not None:
            raise ValueError(
                "the vector env does not render (render_modes is empty); "
                f"got render_mode={config.render_mode!r}"
            )
        self.render_mode = None
        self.single_observation_space = config.observation_space()
        self.single_action_space = config.action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.batch = EpisodeBatch(config, self.num_envs, road_dtype)
        self.parallel = self.num_envs >= PARALLEL_MIN_ENVS if parallel is None else bool(parallel)
        if self.parallel:
            _prefer_sleeping_threads()
        self.starts = EpisodeStarts(self.batch, int(_NUMBA_CONFIG.NUMBA_NUM_THREADS))
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._started = False
        self._info_keys, self._info_columns = config.info_keys, info_columns(config.info_keys)
        self._sensors = SensorLayer(config, self.num_envs)  # the sensor options (.sensors)
        scale = config.action_scale  # the training options (action and reward scales)
        self._scale = None if scale == 1.0 else np.float32(scale)

    # ------------------------------------------------------------------ randomness
    # per env, where VectorEnv has one generator (as SyncVectorEnv's get_attr("np_random") gives)
    @property  # type: ignore[override]
    def np_random(self) -> tuple[np.random.Generator, ...]:
        """The envs' generators (created with random seeds where none was set)."""
        return tuple(self.starts.generator(i) for i in range(self.num_envs))

    @np_random.setter  # type: ignore[override]
    def np_random(self, value: Iterable[np.random.Generator]) -> None:
        self.starts.set_generators(value)

    def _seeds(self, seed: int | list[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            return [int(seed) + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed must be an int, None or a list of {self.num_envs} seeds")
        return seeds

    # ------------------------------------------------------------------ episodes
    def start_envs(
        self,
        envs: Iterable[int],
        seeds: Iterable[int | None] | None = None,
        options: dict[str, Any] | Iterable[dict[str, Any] | None] | None = None,
    ) -> None:
        """Draw new episodes for the envs ``envs`` (indices) and compute their first step.

        ``seeds`` (one per env in ``envs``, None entries keep a generator) and ``options``
        (one dict for all, or one per env) as for the single env's ``reset``; envs not listed
        are left alone. Used by :meth:`reset` and by the SB3 adapter. All or nothing: if a
        seed, an option or an episode draw fails for one env, it raises and no env changes
        (states, roads, generators), as if it had not been called.
        """
        envs = [int(i) for i in envs]
        if len(set(envs)) != len(envs) or not all(0 <= i < self.num_envs for i in envs):
            raise ValueError(f"envs must be distinct indices in [0, {self.num_envs}), got {envs}")
        seeds = [None] * len(envs) if seeds is None else list(seeds)
        if options is None or isinstance(options, dict):
            options = [options] * len(envs)
        options = list(options)
        if len(seeds) != len(envs) or len(options) != len(envs):
            raise ValueError(f"give one seed and one options dict per env ({len(envs)} envs)")
        drawn = self.starts.draw(envs, seeds, options)
        self.batch.mode[:] = SKIP
        self.starts.commit(envs, drawn)
        self.batch.run(self.parallel)
        self.batch.run_passive(envs, self.parallel)
        self._autoreset[envs] = False
        self._add_noise(envs)
        self._sensors.advance(self.batch, envs, (), self.starts.generator)
        self._started = True

    def reset(self, *, seed=None, options: dict[str, Any] | None = None):
        """Reset all envs (or those in ``options["reset_mask"]``); see the module docstring."""
        seeds = self._seeds(seed)
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=bool)
        elif not (
            isinstance(mask, np.ndarray)
            and mask.dtype == np.bool_
            and mask.shape == (self.num_envs,)
        ):
            raise ValueError(
                f"options['reset_mask'] must be a bool array of shape ({self.num_envs},)"
            )
        envs = np.flatnonzero(mask)
        self.start_envs(envs, [seeds[i] for i in envs], options or None)
        return self.observations(), self._infos(mask, np.zeros_like(mask), None)

    def step(self, actions):
        """Step every env (autoresetting those that ended on the last step)."""
        restart = self._autoreset.copy()
        obs, rewards, failed, truncated = self.step_arrays(actions)
        return obs, rewards, failed, truncated, self._infos(restart, ~(restart | failed), failed)

    def step_arrays(self, actions):
        """:meth:`step` without building ``infos``: ``(obs, rewards, terminated, truncated)``."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        batch = self.batch
        n, scale = self.num_envs, self._scale
        a = check_actions(actions, n) if scale is None else scale_actions(actions, scale, n)
        restart = self._autoreset
        finite = np.isfinite(a)  # (the actions of envs that restart are ignored)
        if not (finite.all() or finite[~restart].all()):
            raise ValueError("actions must be finite (NaN or inf given)")
        envs = np.flatnonzero(restart).tolist()
        drawn = self.starts.draw(envs, [None] * len(envs), [None] * len(envs))
        np.clip(a, -1.0, 1.0, out=batch.actions)
        self.starts.commit(envs, drawn)
        self.batch.run(self.parallel)
        batch.run_passive(envs, self.parallel)
        failed = batch.flags[:, 0] > 0
        truncated = batch.flags[:, 1] > 0
        rewards = batch.info[:, 0].copy()
        rewards[failed] = -self.config.reward_weights.failure
        if batch.passive:
            rewards /= batch.passive_cost
        if self.config.noisy:
            self._add_noise(np.flatnonzero(~failed))
        if self._sensors.active:
            stepped = np.flatnonzero(~(failed | restart))
            self._sensors.advance(self.batch, envs, stepped, self.starts.generator)
        self._autoreset = failed | truncated
        return self.observations(), rewards, failed, truncated

    def close_extras(self, **kwargs: Any) -> None:
        """Stop the threads that draw episodes."""
        self.starts.close()

    def _add_noise(self, envs) -> None:
        """``sensor_noise`` on the observations just computed for ``envs`` (their generators)."""
        if self.config.noisy:
            n_ch, std = len(self.config.channels), self.config.sensor_noise
            for i in envs:
                self.batch.obs[i, :n_ch] += std * self.starts.generator(i).standard_normal(n_ch)

    def _infos(self, started, stepped, failed) -> dict[str, Any]:
        penalty = -self.config.reward_weights.failure
        keys = (self._info_keys, self._info_columns)
        infos = sync_infos(self.batch, keys, penalty, started, stepped, failed)
        if self.batch.passive:  # every env has it (reset or step), as PassiveRelativeReward's
            has = started | stepped | (False if failed is None else failed)
            infos["passive_cost"] = np.where(has, self.batch.passive_cost, 0.0)
            infos["_passive_cost"] = has
        return infos

    # ------------------------------------------------------------------ access
    @property
    def autoreset_pending(self) -> np.ndarray:
        """Envs whose episode ended on the last step: the next step starts their next one."""
        return self._autoreset.copy()

    def observations(self) -> np.ndarray:
        """The envs' current observations, shape ``(num_envs, n_obs)`` float32 (a copy)."""
        return self._sensors.observations(self.batch)

    def linear_model(self, env: int | None = None) -> LinearModel:
        """The linearisation of env ``env``'s episode car, or of the nominal one (None)."""
        from .linear_model import build_linear_model  # scipy only when asked for (import time)

        params = None if env is None else self.batch.params[int(env)]
        return build_linear_model(self.config, params)

    @property
    def episode_params(self) -> tuple[Any, ...]:
        """Each env's current episode parameters (the single env's :attr:`episode_params`)."""
        return tuple(self.batch.params)

    def get_attr(self, name: str) -> tuple[Any, ...]:
        """Attribute ``name`` of every env as the single envs have it (:func:`vector_attribute`)."""
        return vector_attribute(self, name)


def _prefer_sleeping_threads() -> None:
    """Select numba's ``workqueue`` threading layer unless the user chose one (module docs)."""
    if "NUMBA_THREADING_LAYER" not in os.environ and _NUMBA_CONFIG.THREADING_LAYER == "default":
        _NUMBA_CONFIG.THREADING_LAYER = "workqueue"


class McPhersonVectorEnv(SuspensionVectorEnv):
    """``gym.make_vec("macpherson_gym/McPherson-v0", num_envs=N)``: N :class:`McPhersonEnv`."""

    env_class = McPhersonEnv


class QuarterCarVectorEnv(SuspensionVectorEnv):
    """``gym.make_vec("macpherson_gym/QuarterCar-v0", num_envs=N)``: N :class:`QuarterCarEnv`."""

    env_class = QuarterCarEnv
