"""Speed of two source trees side by side: before and after a change, alternating runs.

Each run is a fresh process that imports ``macpherson_gym`` from one tree and measures, beside
Pendulum-v1 in the same process (the machine's speed drifts between runs): the single env's
step through ``gym.make`` and its reset, the native vector env's batch step at N = 1024, and
with ``--episodes`` the vector env's rate over whole default episodes with their autoresets.
Runs alternate between the trees; the table gives the best of the runs and the median of the
runs' ratios to Pendulum-v1. It writes nothing::

    git worktree add /tmp/before <commit>
    python -m benchmarks.speed_ab --trees /tmp/before . --rounds 6

Without ``--trees`` it measures this tree once and prints the figures as JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np

ENVS = ("macpherson_gym/McPherson-v0", "macpherson_gym/QuarterCar-v0")


def _best(run: Callable[[int], None], n: int, repeats: int = 5) -> float:
    """Best time of ``run(n)`` over ``repeats`` calls, per unit of ``n`` [s]."""
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        run(n)
        best = min(best, (time.perf_counter() - start) / n)
    return best


def measure(env_ids: list[str], episodes: bool) -> dict[str, float]:
    """Seconds per step (per reset for ``reset``) of each measure; see the module docstring."""
    import gymnasium as gym

    import macpherson_gym  # noqa: F401  (registers the envs of the tree on the path)

    out = {}
    for env_id in ("Pendulum-v1", *env_ids):
        env = gym.make(env_id)
        env.reset(seed=0)
        action = np.full(env.action_space.shape, 0.3, np.float32)

        def step(n: int, env=env, action=action) -> None:
            for _ in range(n):
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    env.reset()

        step(2000)
        out[f"{env_id} step"] = _best(step, 5000)
        if env_id == "Pendulum-v1":
            continue
        out[f"{env_id} reset"] = _best(lambda n, env=env: [env.reset(seed=i) for i in range(n)], 40)
        venv = gym.make_vec(env_id, num_envs=1024)
        venv.reset(seed=0)
        zeros = np.zeros((1024, 1), np.float32)
        out[f"{env_id} vec1024 step"] = _best(
            lambda n, venv=venv, zeros=zeros: [venv.step(zeros) for _ in range(n)], 30, 3
        )
        if episodes:  # two whole episodes and their autoresets, per env-step
            steps = 2 * venv.unwrapped.config.max_steps + 2
            start = time.perf_counter()
            for _ in range(steps):
                venv.step(zeros)
            out[f"{env_id} vec1024 with autoresets"] = (time.perf_counter() - start) / steps
        venv.close()
    return out


def compare(trees: list[pathlib.Path], rounds: int, env_ids: list[str], episodes: bool) -> str:
    """The Markdown table of alternating runs in ``trees`` (the first is "before")."""
    runs: dict[pathlib.Path, list[dict[str, float]]] = {tree: [] for tree in trees}
    args = [sys.executable, str(pathlib.Path(__file__).resolve()), "--envs", *env_ids]
    args += ["--episodes"] if episodes else []
    for _ in range(rounds):
        for tree in trees:
            env = dict(os.environ, PYTHONPATH=str(tree))
            done = subprocess.run(args, cwd=tree, env=env, capture_output=True, text=True)
            if done.returncode:
                raise SystemExit(f"error: the run in {tree} failed:\n{done.stderr[-2000:]}")
            runs[tree].append(json.loads(done.stdout.strip().splitlines()[-1]))
    before, after = (runs[t] for t in trees)
    lines = ["| measure [us] | before | after | after / before | same, as ratios to Pendulum |",
             "|---|---|---|---|---|"]  # fmt: skip
    for key in before[0]:
        b, a = min(r[key] for r in before), min(r[key] for r in after)
        rb = np.median([r[key] / r["Pendulum-v1 step"] for r in before])
        ra = np.median([r[key] / r["Pendulum-v1 step"] for r in after])
        lines.append(f"| {key} | {b * 1e6:.2f} | {a * 1e6:.2f} | {a / b:.3f} | {ra / rb:.3f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trees", nargs=2, type=pathlib.Path, metavar=("BEFORE", "AFTER"))
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--envs", nargs="+", default=list(ENVS))
    parser.add_argument("--episodes", action="store_true", help="also whole episodes")
    args = parser.parse_args(argv)
    if args.trees is None:
        print(json.dumps(measure(args.envs, args.episodes)))
        return
    trees = [tree.resolve() for tree in args.trees]
    print(compare(trees, args.rounds, args.envs, args.episodes))


if __name__ == "__main__":
    main()
