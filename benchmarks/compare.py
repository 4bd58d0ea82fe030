"""The controller comparison: passive, optimised passive, skyhook family, LQR, preview LQR, RL.

``python -m benchmarks.compare`` evaluates every controller on the versioned evaluation suite
(:mod:`macpherson_gym.evaluation`) for both envs, prints the summary table and writes
``results/compare/`` (``summary.md``, ``scenarios.csv``, ``pareto.png``, ``bump.png``). Ratios
are to default passive on the same road seeds; the normalised score is 0 for passive and 1 for
LQR; intervals are 95 % over road seeds. RL policies are evaluated when shipped in
``agents/policies/`` and skipped with a message otherwise. ``--quick`` is a small version for CI.
"""

from __future__ import annotations

import argparse
import pathlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym

import agents
from agents.optimise import optimise_passive
from benchmarks.compare_report import write_report
from benchmarks.progress import Progress
from macpherson_gym.evaluation import SUITE, evaluate, rollout

ENV_IDS = ("macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0")
PREVIEW_STEPS = 50  # 0.5 s of road preview at dt = 0.01 s
OUT = pathlib.Path("results/compare")
#: The comfort-oriented preview task: the reward's handling weight times this factor (McPherson
#: 34.8 -> 8.7). Preview LQR designed for it cuts Wk by ~45 % at less tyre load than passive,
#: the yardstick of a preview policy trained with the same weights (README, Training).
COMFORT_HANDLING_FACTOR = 0.25


def comfort_weights(env: gym.Env) -> dict[str, float]:
    """Reward weights of the comfort-oriented preview task for ``env``."""
    return {"handling": env.unwrapped.weights.handling * COMFORT_HANDLING_FACTOR}


@dataclass
class Controller:
    """How to build one controller for a scenario's env, and which env options it needs."""

    name: str
    factory: Callable[[gym.Env], Any]
    env_kwargs: dict[str, Any] = field(default_factory=dict)


def controllers(env_id: str, args: argparse.Namespace, log: Callable[[str], None]):
    """The controllers compared on ``env_id`` (RL ones only where a policy is shipped)."""
    out = [Controller(n, lambda env, n=n: agents.make(n, env))
           for n in ("passive", "skyhook", "groundhook", "hybrid", "lqr")]  # fmt: skip
    out.append(Controller("lqr_preview", lambda env: agents.make("lqr_preview", env),
                          {"preview": PREVIEW_STEPS}))  # fmt: skip
    out.append(Controller("lqr_preview_comfort",  # designed for comfort, scored on the reward
                          lambda env: agents.make("lqr_preview", env, weights=comfort_weights(env)),
                          {"preview": PREVIEW_STEPS}))  # fmt: skip
    if not args.no_optimise:
        opt = optimise_passive(env_id, episodes=args.opt_episodes, max_evaluations=args.opt_evals)
        log(f"{env_id}: optimised passive ks x{opt.ks_factor:.3f}, cs x{opt.cs_factor:.3f} "
            f"(cost {opt.nominal_cost:.4f} -> {opt.cost:.4f} on {args.opt_episodes} default "
            f"episodes, {opt.evaluations} evaluations)")  # fmt: skip
        out.insert(1, Controller("passive_opt", lambda env: agents.make("passive", env),
                                 {"params": opt.params}))  # fmt: skip
    for algo in ("ppo", "sac"):
        base = agents.shipped_policy_path(env_id, algo)
        paths = sorted(base.parent.glob(f"{base.stem}*.npz"))  # e.g. also ..._ppo_preview50.npz
        if not paths:
            log(f"{env_id}: no shipped {algo} policy ({base}): skipped")
        for path in paths:
            policy = agents.policy.load_policy(path)
            name = algo + path.stem[len(base.stem):]
            out.append(Controller(name, lambda env, p=policy: p, dict(policy.env_options)))
    return out


FRONTIER_FACTORS = (0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0)


def lqr_frontier(env_id: str, passive: list, scenarios, seeds: int) -> list[dict]:
    """LQR designed with the handling weight scaled by each factor: ISO mean ratios to passive."""
    from macpherson_gym.scoring import ratio_to

    iso = [s for s in scenarios if s.random]
    points = []
    for factor in FRONTIER_FACTORS:
        def factory(env, f=factor):
            w = env.unwrapped.weights
            return agents.make("lqr", env, weights={"handling": w.handling * f})

        recs = evaluate(None, env_id, policy_factory=factory, scenarios=iso, n_seeds=seeds)
        point = {"factor": factor}
        for key in ("acc_wk_rms", "tyre_load_ratio_rms", "travel_rms_m"):
            ratios = ratio_to(recs, passive, key)
            point[key] = float(sum(sum(v) / len(v) for v in ratios.values()) / len(ratios))
        points.append(point)
    return points


def bump_histories(env_id: str, ctrls: list[Controller]) -> dict[str, dict]:
    """Rollouts of every controller over the 5 cm bump at 10 m/s."""
    sc = next(s for s in SUITE if s.name == "bump-5cm@10")
    out = {}
    for c in ctrls:
        env = gym.make(env_id, road=sc.road, speed=sc.speed_mps, duration_s=3.0, **c.env_kwargs)
        out[c.name] = rollout(env, c.factory(env), seed=0)
    return out


def run(args: argparse.Namespace) -> dict[str, dict[str, list]]:
    """Evaluate every controller on every env; ``{env_id: {controller: records}}``."""
    scenarios = SUITE if not args.quick else tuple(s for s in SUITE if s.name in QUICK)
    results: dict[str, dict[str, list]] = {}
    notes: list[str] = []
    args.frontier, args.histories = {}, {}
    for env_id in args.envs:
        ctrls = controllers(env_id, args, notes.append)
        n_eps = sum(args.seeds if s.random else 1 for s in scenarios) * len(ctrls)
        results[env_id] = {}
        with Progress(n_eps, env_id.split("/")[1]) as bar:
            for c in ctrls:
                results[env_id][c.name] = evaluate(
                    None, env_id, policy_factory=c.factory, env_kwargs=c.env_kwargs,
                    scenarios=scenarios, n_seeds=args.seeds,
                    on_episode=lambda sc, seed, c=c: bar.update(f"{c.name} {sc}"),
                )  # fmt: skip
        args.histories[env_id] = bump_histories(env_id, ctrls)
        if args.frontier_seeds:
            args.frontier[env_id] = lqr_frontier(
                env_id, results[env_id]["passive"], scenarios, min(args.frontier_seeds, args.seeds)
            )
    for line in notes:
        print(line)
    return results


QUICK = ("ISO-B@20", "ISO-C@20", "bump-5cm@10", "step-5cm@10")


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", nargs="+", default=list(ENV_IDS))
    parser.add_argument("--seeds", type=int, default=5, help="road seeds per ISO scenario")
    parser.add_argument("--quick", action="store_true", help="4 scenarios, 2 seeds (CI)")
    parser.add_argument("--no-optimise", action="store_true", help="skip optimised passive")
    parser.add_argument("--opt-episodes", type=int, default=8)
    parser.add_argument("--opt-evals", type=int, default=40)
    parser.add_argument("--frontier-seeds", type=int, default=2)
    parser.add_argument("--out", type=pathlib.Path, default=OUT)
    args = parser.parse_args(argv)
    if args.quick:
        args.seeds, args.opt_episodes, args.opt_evals, args.frontier_seeds = 2, 2, 8, 1
    results = run(args)
    print(write_report(results, args))


if __name__ == "__main__":
    main()
