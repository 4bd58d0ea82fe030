"""Measurements of :mod:`benchmarks.throughput`: each returns plain numbers (seconds, rates).

Timings are the best of a few repeats (the fastest run is the one least disturbed by other
processes on the machine); rates are steps per second of wall time.
"""

from __future__ import annotations

import json
import operator
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable

import gymnasium as gym
import numpy as np

import macpherson_gym  # noqa: F401  (registers the envs)
from macpherson_gym.envs.checks import check_action
from macpherson_gym.envs.episode import info_columns

__all__ = [
    "best_time",
    "single_env_rate",
    "step_breakdown",
    "vector_env_rates",
    "cartpole_vector_rate",
    "ppo_frames_per_second",
    "fresh_process",
    "WARM_START",
]


def best_time(function: Callable[[], object], calls: int, repeats: int = 3) -> float:
    """Best (smallest) mean wall time of ``calls`` calls of ``function`` [s], over ``repeats``."""
    function()
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            function()
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def _actions(space: gym.Space, n: int, seed: int = 0) -> list:
    space.seed(seed)
    return [space.sample() for _ in range(n)]


def single_env_rate(env_id: str, steps: int) -> float:
    """Steps/s through ``gym.make`` (all wrappers), random actions, resets included [1/s]."""
    env = gym.make(env_id)
    env.reset(seed=0)
    actions = _actions(env.action_space, steps)

    def run() -> None:
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()

    return steps / best_time(run, 1)


def step_breakdown(env_id: str, calls: int = 20_000) -> dict[str, float]:
    """Where a single-env step goes [s per step]: wrappers, kernel, action check, observation,
    info, the rest of ``step`` in Python, and the episode reset spread over the episode."""
    env = gym.make(env_id)
    env.reset(seed=0)
    core = env.unwrapped
    a = np.full(1, 0.3, np.float32)
    batch = core.batch
    counters, obs_row, info_row = batch.counters, batch.obs[0], batch.info[0]
    serial = batch.kernels[0]
    keys = core.config.info_keys
    pick = operator.itemgetter(*info_columns(keys))

    def wrapped() -> None:
        env.step(a)
        counters[0, 0] = 1  # stay inside the episode

    def unwrapped() -> None:
        core.step(a)
        counters[0, 0] = 1

    def kernel() -> None:
        serial(*batch.kernel_args)
        counters[0, 0] = 1

    out = {
        "total": best_time(wrapped, calls),
        "env.step": best_time(unwrapped, calls),
        "kernel": best_time(kernel, calls),
        "action check": best_time(lambda: check_action(a), calls),
        # what step() does with the kernel's rows: a float32 observation, the info dict
        "observation": best_time(lambda: obs_row.astype(np.float32), calls),
        "info": best_time(lambda: dict(zip(keys, pick(info_row.tolist()), strict=True)), calls),
        "reset per step": best_time(lambda: core.reset(), 50) / core.max_steps,
    }
    out["wrappers"] = out["total"] - out["env.step"]
    parts = ("kernel", "action check", "observation", "info")
    out["rest of step"] = out["env.step"] - sum(out[k] for k in parts)
    return out


def vector_env_rates(env_id: str, n_envs: int, steps: int) -> dict[str, float]:
    """Batch-step times of the native vector env [s] and env-steps/s [1/s].

    ``step`` is a step inside the episodes (no env resets), ``step_arrays`` the same without
    building ``infos``; ``reset`` starts all N episodes (road synthesis for each); ``amortised``
    is the rate over whole episodes, ``N T / (T step + reset)`` with ``T`` steps per episode.
    """
    venv = gym.make_vec(env_id, num_envs=n_envs).unwrapped
    start = time.perf_counter()
    venv.reset(seed=0)
    reset = time.perf_counter() - start
    actions = np.zeros((n_envs, 1), np.float32)
    steps = min(steps, (venv.config.max_steps - 1) // 6)  # 6 runs, all inside the first episode
    best = {"step": np.inf, "step_arrays": np.inf}
    for _ in range(3):
        for name in best:
            method = getattr(venv, name)
            start = time.perf_counter()
            for _ in range(steps):
                method(actions)
            best[name] = min(best[name], (time.perf_counter() - start) / steps)
    t_ep = venv.config.max_steps
    return {
        **best,
        "reset": reset,
        "rate": n_envs / best["step"],
        "amortised": n_envs * t_ep / (t_ep * best["step"] + reset),
        "road_bytes": float(venv.batch.road.nbytes),
        "batch_bytes": float(venv.batch.road.nbytes + venv.batch.floats.nbytes),
    }


def cartpole_vector_rate(n_envs: int, steps: int) -> float:
    """Env-steps/s of Gymnasium's own CartPole-v1 vector env (random actions, its autoresets)."""
    venv = gym.make_vec("CartPole-v1", num_envs=n_envs, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    actions = _actions(venv.action_space, 64)

    def run() -> None:
        for k in range(steps):
            venv.step(actions[k % 64])

    return n_envs * steps / best_time(run, 1)


NO_RENDER = {"render_mode": None}  # SB3's make_vec_env asks for "rgb_array" otherwise


def ppo_frames_per_second(env_id: str, timesteps: int) -> float:
    """SB3 PPO training frames/s (default hyperparameters, one env in SB3's DummyVecEnv with
    Monitor, as ``PPO("MlpPolicy", env_id)`` builds it, one torch thread on the CPU) [1/s]."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)  # small MLPs: one thread is fastest, and robust to a shared CPU

    model = PPO(
        "MlpPolicy",
        make_vec_env(env_id, n_envs=1, seed=0, env_kwargs=NO_RENDER),
        seed=0,
        device="cpu",
    )
    start = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    return timesteps / (time.perf_counter() - start)


#: Fresh-process start (import, gym.make, reset, first step), timed inside the process.
WARM_START = """
import time
t0 = time.perf_counter()
import gymnasium as gym, numpy as np, macpherson_gym
t1 = time.perf_counter()
env = gym.make("macpherson_gym/McPherson-v0")
t2 = time.perf_counter()
env.reset(seed=0)
t3 = time.perf_counter()
env.step(np.zeros(1, np.float32))
t4 = time.perf_counter()
if VECTOR:
    venv = gym.make_vec("macpherson_gym/McPherson-v0", num_envs=64, parallel=True)
    venv.reset(seed=0)
    venv.step(np.zeros((64, 1), np.float32))
t5 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "gym.make": t2 - t1, "reset": t3 - t2,
                  "first step": t4 - t3, "vector env N=64 (parallel kernel)": t5 - t4}))
"""


def fresh_process(cold: bool = False, vector: bool = False) -> dict[str, float]:
    """Times [s] of :data:`WARM_START` in a new interpreter, and its whole wall time.

    ``cold``: numba's cache in an empty directory, so every kernel is compiled (first call).
    """
    env = dict(os.environ)
    with tempfile.TemporaryDirectory() as cache:
        if cold:
            env["NUMBA_CACHE_DIR"] = cache
        code = "import json\nVECTOR = " + repr(vector) + "\n" + WARM_START
        start = time.perf_counter()
        res = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
        )
        wall = time.perf_counter() - start
    out = json.loads(res.stdout.strip().splitlines()[-1])
    out["process wall"] = wall
    return out
