"""Passive-car summary: step, bump and pothole responses and ISO 8608 road metrics.

``python -m benchmarks.demo`` prints, for each env, the passive car's peak and 2 % settling time
of body displacement and acceleration over the default events, and its comfort, road-holding
and working-space metrics on ISO 8608 roads.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import macpherson_gym
from macpherson_gym import metrics
from macpherson_gym.evaluation import rollout
from macpherson_gym.roads import ISO8608, Bump, Pothole, Step

EVENTS = {
    "step 5 cm @10 m/s": (Step(0.05, start_m=1.0), 10.0),
    "bump 5 cm x 1 m @10 m/s": (Bump(0.05, 1.0, start_m=1.0), 10.0),
    "pothole 5 cm x 1 m @10 m/s": (Pothole(0.05, 1.0, start_m=1.0), 10.0),
}
ISO_CASES = {f"ISO {c} @20 m/s": (ISO8608(c), 20.0) for c in "ABC"}


def event_rows(env_id: str) -> list[str]:
    """Peak and settling time of body displacement and acceleration per event."""
    rows = []
    for name, (road, speed) in EVENTS.items():
        env = gym.make(env_id, road=road, speed=speed, duration_s=5.0)
        out = rollout(env, None, seed=0)
        dt, t0 = float(out["dt"]), road.start_m / speed
        final = road.height if isinstance(road, Step) else None
        disp, acc = out["body_disp_m"], out["body_acc_mps2"]
        rows.append(
            f"| {name} | {metrics.peak(disp).value * 1e3:+.1f} | "
            f"{metrics.settling_time(disp, dt, t0=t0, final=final):.2f} | "
            f"{metrics.peak(acc).value:+.2f} | {metrics.settling_time(acc, dt, t0=t0):.2f} |"
        )
    return rows


def iso_rows(env_id: str, seeds: int) -> list[str]:
    """Mean metrics over ``seeds`` roads per ISO case."""
    rows = []
    for name, (road, speed) in ISO_CASES.items():
        env = gym.make(env_id, road=road, speed=speed)
        p = env.unwrapped.params
        vals = []
        for seed in range(seeds):
            out = rollout(env, None, seed=seed)
            vals.append(metrics.summarize(
                body_acc_mps2=out["body_acc_mps2"], dynamic_tyre_load_n=out["dynamic_tyre_load_n"],
                suspension_travel_m=out["suspension_travel_m"],
                actuator_force_n=out["actuator_force_n"], dt=float(out["dt"]),
                static_tyre_load_n=p.static_tyre_load_n, travel_limit_m=p.travel_limit_m,
            ) | {"cost": -out["reward"].mean()})  # fmt: skip
        m = {k: np.mean([v[k] for v in vals]) for k in vals[0]}
        rows.append(
            f"| {name} | {m['acc_rms']:.3f} | {m['acc_wk_rms']:.3f} | "
            f"{m['tyre_load_ratio_rms']:.3f} | {m['travel_rms_m'] * 1e3:.1f} | {m['cost']:.3f} |"
        )
    return rows


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3, help="road seeds per ISO case")
    args = parser.parse_args(argv)
    for env_id in macpherson_gym._ENVS:
        print(f"\n## {env_id}: passive car\n")
        print("| event | body disp. peak [mm] | settling [s] | body acc. peak [m/s^2] "
              "| settling [s] |")
        print("|---|---|---|---|---|")
        print("\n".join(event_rows(env_id)))
        print(f"\n| road ({args.seeds} seeds) | acc RMS [m/s^2] | Wk acc RMS [m/s^2] "
              "| tyre-load ratio RMS | travel RMS [mm] | cost |")
        print("|---|---|---|---|---|---|")
        print("\n".join(iso_rows(env_id, args.seeds)))


if __name__ == "__main__":
    main()
