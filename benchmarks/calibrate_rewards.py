"""Calibrate an env's default reward weights on its default road distribution (SPEC §8).

With the passive car (zero action) on the default roads and speeds, the raw (unweighted) terms
are averaged over many episodes; then ``comfort = 1``, ``handling`` makes the mean handling term
equal the mean comfort term, ``travel`` and ``camber`` make theirs a tenth of it, and ``effort``
and ``bump_stop`` make a command of RMS 0.1 (10 % of the force limit) and a 1 cm bump-stop
penetration cost 1 % and 100 % of the mean comfort term. Where the tyre load is the force the
tyre carries (``tyre_load="contact"``: the v1 envs), ``contact_loss = handling``: a step off the
road costs the handling term of the full static load (ratio -1) again.

Run ``python -m benchmarks.calibrate_rewards --env macpherson_gym/QuarterCar-v0``; the printed
weights are the env's defaults (its docstring records this output).
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import macpherson_gym  # noqa: F401
from macpherson_gym.rewards import BUMP_STOP_SCALE_M

UNIT_WEIGHTS = {
    "comfort": 1.0,
    "handling": 1.0,
    "camber": 1.0,
    "travel": 1.0,
    "effort": 1.0,
    "bump_stop": 1.0,
    "contact_loss": 1.0,
}


def raw_term_means(env_id: str, episodes: int, seed: int = 0) -> dict[str, float]:
    """Mean unweighted terms of the passive car over ``episodes`` default episodes."""
    env = gym.make(env_id, reward_weights=UNIT_WEIGHTS)
    sums: dict[str, float] = {}
    steps = 0
    for ep in range(episodes):
        env.reset(seed=seed + ep)
        done = False
        while not done:
            _, _, term, trunc, info = env.step(np.zeros(1, np.float32))
            for name, value in info["reward_terms"].items():
                sums[name] = sums.get(name, 0.0) - value
            steps += 1
            done = term or trunc
    return {name: total / steps for name, total in sums.items()}


def weights_from_means(means: dict[str, float], tyre_load: str = "spring") -> dict[str, float]:
    """The calibration rule of the module docstring (3 significant digits); with the tyre load
    as the tyre carries it (``tyre_load="contact"``, the v1 envs) also ``contact_loss``."""
    comfort = means["comfort"]
    out = {
        "comfort": 1.0,
        "handling": comfort / means["handling"],
        "travel": 0.1 * comfort / means["travel"],
        "camber": 0.1 * comfort / means["camber"] if means.get("camber", 0.0) > 0 else 0.0,
        "effort": 0.01 * comfort / 0.1**2,
        "bump_stop": comfort / (0.01 / BUMP_STOP_SCALE_M) ** 2,
    }
    if tyre_load == "contact":  # a step off the road costs its handling term again
        out["contact_loss"] = out["handling"]
    return {k: float(f"{v:.3g}") for k, v in out.items()}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="macpherson_gym/QuarterCar-v0")
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    means = raw_term_means(args.env, args.episodes, args.seed)
    print(f"{args.env}: passive car, {args.episodes} default episodes (seeds {args.seed}..)")
    for name, value in means.items():
        print(f"  mean raw {name:<10s} {value:.6g}")
    tyre_load = gym.make(args.env).unwrapped.config.tyre_load
    weights = weights_from_means(means, tyre_load)
    print("RewardWeights(" + ", ".join(f"{k}={v!r}" for k, v in weights.items()) + ")")


if __name__ == "__main__":
    main()
