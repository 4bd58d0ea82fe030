"""Training and evaluation envs: SB3 vector envs over ``gym.make``, seeds, VecNormalize.

Seeds: the ``n`` training envs of run seed ``s`` start from road seeds ``1000 s + n k + i`` (env
``i``, ``k`` resumes so far), so runs of different seeds never share a road stream; evaluation
during training uses the fixed episodes :func:`eval_seeds` (from
:data:`TRAINING_EVAL_SEED_BASE`, apart from the training seeds and from the benchmark suite's
``macpherson_gym.evaluation.EVAL_SEED_BASE``), the same at every evaluation.
"""

from __future__ import annotations

import pathlib
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import (
    DummyVecEnv,
    SubprocVecEnv,
    VecEnv,
    VecMonitor,
    VecNormalize,
)

import macpherson_gym  # noqa: F401  (registers the envs, also in subprocesses)

__all__ = [
    "TRAINING_EVAL_SEED_BASE",
    "VEC_KINDS",
    "EpisodeSeeds",
    "eval_seeds",
    "train_seed",
    "make_env",
    "make_train_env",
    "native_options",
    "native_vec_env",
    "make_eval_env",
    "normalize",
    "episode_costs",
    "baseline_levels",
    "run_metrics",
    "run_wrappers",
    "measure_wrappers",
]

#: first road seed of the evaluation episodes during training (the suite's start at 1e6)
TRAINING_EVAL_SEED_BASE = 2_000_000
SEED_STRIDE = 1000  # road seeds per run seed: runs never share a training road stream
VEC_KINDS = ("dummy", "subproc", "native")


def eval_seeds(n: int) -> list[int]:
    """Road seeds of the ``n`` fixed evaluation episodes used during training."""
    return [TRAINING_EVAL_SEED_BASE + i for i in range(n)]


def train_seed(seed: int, n_envs: int = 1, segment: int = 0) -> int:
    """First road seed of the ``n_envs`` training envs of run ``seed`` after ``segment`` resumes."""
    top = TRAINING_EVAL_SEED_BASE // (2 * SEED_STRIDE)
    if not 0 <= seed < top:
        raise ValueError(f"seed must be in [0, {top}), got {seed}")
    if n_envs * (segment + 1) > SEED_STRIDE:
        raise ValueError(
            f"{segment} resumes of {n_envs} envs exhaust the run's {SEED_STRIDE} seeds"
        )
    return SEED_STRIDE * seed + n_envs * segment


class EpisodeSeeds(gym.Wrapper):
    """Reset each episode with the next seed of a fixed list (cyclic); :meth:`rewind` restarts."""

    def __init__(self, env: gym.Env, seeds: list[int]) -> None:
        super().__init__(env)
        self.seeds, self.index = list(seeds), 0

    def rewind(self) -> None:
        """Start again from the first seed (before each evaluation)."""
        self.index = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        if seed is None:
            seed = self.seeds[self.index % len(self.seeds)]
            self.index += 1
        return self.env.reset(seed=seed, options=options)


def make_env(
    env_id: str, env_kwargs: dict[str, Any], wrappers: Sequence[tuple[type, dict]] = ()
) -> gym.Env:
    """``gym.make(env_id, **env_kwargs)`` wrapped in ``wrappers`` (in order); ``env_id`` must be
    one of this package's (:func:`train.runs.check_env_id`: another would import its module)."""
    from train.residual import residual_wrapper
    from train.runs import check_env_id

    residual_wrapper(wrappers)  # a ResidualAction last, once, without ActionScale
    env = gym.make(check_env_id(env_id), **env_kwargs)
    for cls, kwargs in wrappers:
        env = cls(env, **kwargs)
    return env


def make_train_env(
    env_id: str,
    n_envs: int,
    env_kwargs: dict[str, Any],
    monitor_file: pathlib.Path,
    vec: str = "dummy",
    wrappers: Sequence[tuple[type, dict]] = (),
) -> VecEnv:
    """``n_envs`` training envs in an SB3 vector env, episode statistics in ``monitor_file``.

    ``vec`` is ``"dummy"`` (one process), ``"subproc"`` (one process per env) or ``"native"``
    (the library's batched vector env through its SB3 adapter, see :func:`native_vec_env`, with
    the wrappers as env options, :func:`native_options`: the same rollouts as ``"dummy"``).
    ``wrappers`` (the YAML's ``env_wrapper``, as :class:`train.config.Hyperparams` holds it)
    wrap each env in order; the episode statistics are those of the wrapped reward.
    """
    from train.runs import check_env_id

    if vec not in VEC_KINDS:
        raise ValueError(f"vec must be one of {VEC_KINDS}, got {vec!r}")
    env_id = check_env_id(env_id)
    from train.residual import inner_wrappers, wrap_vec

    inner = inner_wrappers(wrappers)  # a ResidualAction wraps the vector env
    if vec == "native":
        venv = native_vec_env(env_id, n_envs, {**env_kwargs, **native_options(inner)})
    else:
        make = partial(make_env, env_id, env_kwargs, inner)
        fns: list[Callable[[], gym.Env]] = [make] * n_envs
        venv = SubprocVecEnv(fns) if vec == "subproc" else DummyVecEnv(fns)
    venv = wrap_vec(venv, env_id, env_kwargs, wrappers)
    monitor_file.parent.mkdir(parents=True, exist_ok=True)
    return VecMonitor(venv, str(monitor_file))


def native_options(wrappers: Sequence[tuple[type, dict]]) -> dict[str, Any]:
    """The env options that do what ``wrappers`` do, for the native vector env (which has no
    per-env wrappers): :class:`~macpherson_gym.wrappers.RoadDistribution` gives ``road`` and
    ``speed``, :class:`~macpherson_gym.wrappers.PassiveRelativeReward`
    ``reward_normalization="passive"`` and ``passive_cost_floor``, and
    :class:`~macpherson_gym.wrappers.ActionScale` ``action_scale``; the same episodes, rewards
    and actions, bit for bit (``tests/envs/test_training_options.py``).
    :class:`~macpherson_gym.agents.residual.ResidualAction` has no option: :func:`make_train_env`
    wraps the vector env (:func:`train.residual.wrap_vec`).

    Raises
    ------
    ValueError
        For another wrapper (it has no env option).
    """
    from macpherson_gym import wrappers as w
    from macpherson_gym.agents.residual import ResidualAction

    options: dict[str, Any] = {}
    for cls, kwargs in wrappers:
        if cls is w.RoadDistribution:
            options.update({k: v for k, v in kwargs.items() if v is not None})
        elif cls is w.PassiveRelativeReward:
            floor = kwargs.get("min_cost", w.PASSIVE_COST_FLOOR)
            options.update(reward_normalization="passive", passive_cost_floor=floor)
        elif cls is w.ActionScale:
            options["action_scale"] = kwargs.get("scale", 1.0)
        elif cls is ResidualAction:
            continue  # around the vector env: train.residual.wrap_vec
        else:
            raise ValueError(
                f"--vec native runs the env_wrapper entries as env options; {cls.__name__} has "
                "none (use --vec dummy or subproc)"
            )
    return options


def native_vec_env(env_id: str, n_envs: int, env_kwargs: dict[str, Any]) -> VecEnv:
    """The library's native batched vector env through its SB3 adapter (same rollouts as dummy)."""
    from macpherson_gym.vector import sb3 as adapter

    return adapter.make_vec_env(env_id, n_envs, **env_kwargs)


def make_eval_env(
    env_id: str,
    env_kwargs: dict[str, Any],
    seeds: list[int],
    wrappers: Sequence[tuple[type, dict]] = (),
) -> VecEnv:
    """One env that plays the fixed evaluation episodes ``seeds`` in order, over and over.

    Wrapped like the training envs (``wrappers``, then VecMonitor, as SB3's normalisation sync
    requires), so that an evaluation measures what training optimises (as in rl-zoo3).
    """
    from train.residual import inner_wrappers, wrap_vec

    inner = inner_wrappers(wrappers)
    venv = DummyVecEnv([lambda: EpisodeSeeds(make_env(env_id, env_kwargs, inner), seeds)])
    return VecMonitor(wrap_vec(venv, env_id, env_kwargs, wrappers))


def measure_wrappers(wrappers: Sequence[tuple[type, dict]]) -> list[tuple[type, dict]]:
    """The wrappers that set the episodes and the cost, not the action's scale: the cost of a
    torch-free controller (a baseline, an exported policy) acting in the env's own units."""
    return [(cls, kw) for cls, kw in wrappers if not issubclass(cls, gym.ActionWrapper)]


def run_wrappers(config: dict[str, Any]) -> list[tuple[type, dict]]:
    """The env wrappers of a run (its YAML's ``env_wrapper``) from its ``config.yml``."""
    from train.config import env_wrappers

    return env_wrappers(config["hyperparams"].get("env_wrapper"))


def normalize(
    venv: VecEnv, options: dict[str, Any] | None, stats: pathlib.Path | None, *, training: bool
) -> VecEnv:
    """Wrap ``venv`` in VecNormalize (``options``; None: unchanged), loading ``stats`` if given.

    The evaluation copy (``training=False``) never updates its statistics nor scales rewards.
    """
    if options is None:
        return venv
    if stats is not None:
        out = VecNormalize.load(str(stats), venv)
    else:
        out = VecNormalize(venv, **options)
    out.training = training
    if not training:
        out.norm_reward = False
    return out


def episode_costs(
    factory: Callable[[gym.Env], Any],
    env_id: str,
    env_kwargs: dict[str, Any],
    seeds: list[int],
    wrappers: Sequence[tuple[type, dict]] = (),
) -> np.ndarray:
    """Cost (mean ``-reward`` per step) on each episode of ``seeds``, torch-free; ``(len(seeds),)``.

    ``factory(env)`` builds the policy for the env (e.g. ``lambda env: agents.make("lqr", env)``);
    the episodes are those of :func:`make_eval_env` with the same seeds and ``wrappers`` (with
    :class:`~macpherson_gym.wrappers.PassiveRelativeReward` the cost is the ratio to passive;
    action wrappers are left out, see :func:`measure_wrappers`).
    """
    from macpherson_gym.evaluation import rollout

    env = make_env(env_id, env_kwargs, measure_wrappers(wrappers))
    agent = factory(env)
    return np.array([-np.mean(rollout(env, agent, seed=s)["reward"]) for s in seeds])


def baseline_levels(
    env_id: str,
    env_kwargs: dict[str, Any],
    seeds: list[int],
    wrappers: Sequence[tuple[type, dict]] = (),
) -> dict[str, float]:
    """Mean cost of passive and LQR (and preview LQR with ``preview``) on the episodes ``seeds``.

    LQR needs the full state (``observation="state"``); with sensors only passive is given.
    """
    from macpherson_gym import agents
    from macpherson_gym.agents.base import core_env

    core = core_env(make_env(env_id, env_kwargs)).config  # the id's options count too
    names = ["passive"]
    if core.observation == "state":
        names.append("lqr")
        if core.preview:
            names.append("lqr_preview")
    out = {}
    for name in names:
        costs = episode_costs(partial(agents.make, name), env_id, env_kwargs, seeds, wrappers)
        out[name] = float(np.mean(costs))
    return out


def run_metrics(run_dir: pathlib.Path, config: dict, session: dict[str, Any]) -> dict[str, Any]:
    """``metrics.json`` of a run: ``session`` (timesteps, speed) and the cost of its exported
    ``policy.npz``, of its best evaluation and of passive and LQR on its evaluation episodes."""
    from macpherson_gym.agents.policy import load_policy
    from train.callbacks import read_evaluations

    env_id, env_kwargs, seeds = config["env_id"], config["env_kwargs"], config["eval_seeds"]
    wrappers = run_wrappers(config)
    policy = load_policy(run_dir / "policy.npz")
    costs = episode_costs(lambda env: policy, env_id, env_kwargs, seeds, wrappers)
    out = {
        "env_id": env_id,
        "algo": config["algo"],
        "seed": config["seed"],
        "env_kwargs": env_kwargs,
        **session,
        "eval_seeds": seeds,
        "eval_costs": [float(c) for c in costs],
        "eval_cost_mean": float(np.mean(costs)),
        "eval_cost_std": float(np.std(costs)),
    }
    log = run_dir / "eval" / "evaluations.npz"
    if log.is_file():
        steps, cost = read_evaluations(log)
        out.update(best_eval_cost=float(cost.min()), best_eval_timesteps=int(steps[cost.argmin()]))
    out["levels"] = baseline_levels(env_id, env_kwargs, seeds, wrappers)
    return out
