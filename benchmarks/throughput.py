"""Speed of the envs beside Gymnasium's own, measured side by side in one run (SPEC section 10).

``python -m benchmarks.throughput [--quick] [--out results/throughput.md]`` measures

- ``McPherson-v1`` and ``QuarterCar-v1`` single envs through ``gym.make`` against
  ``Pendulum-v1`` through ``gym.make`` (target: at least 2x its steps/s), with a per-step
  breakdown (wrappers, kernel, action check, observation, info, reset);
- the native vector env at N = 1, 64, 1024, 8192 against ``CartPole-v1``'s vector env (target:
  1 000 000 env-steps/s at N = 1024 over whole episodes), inside episodes and over whole
  episodes (autoresets with road synthesis, best of 3), with the road memory;
- training on the batched env (:mod:`.throughput_training`): McPherson-v1 at N = 1024 over
  whole episodes with the training distribution and the passive normaliser (target: 500 000),
  and SB3 PPO frames/s through ``--vec native`` against ``DummyVecEnv``, same envs and network;
- the real-time factor (simulated seconds per wall second);
- SB3 PPO frames/s on ``McPherson-v1`` against ``Pendulum-v1`` (target: at least 90 %);
- the warm start of a fresh process (kernels cached: import, ``gym.make``, reset, first step;
  target: under 1 s) and the first-call compile time (empty cache);
- the RK4 substep's accuracy on a bump against a tight ``solve_ivp`` (:mod:`.substeps`).

It prints the tables and writes them to ``results/throughput.md``. ``--quick`` shortens every
measurement (PPO 2048 steps instead of 4096, N = 8192 fewer steps, no compile-time run) and
writes ``runs/throughput-quick.md`` instead, leaving the committed results alone.
"""

from __future__ import annotations

import argparse
import datetime
import os
import pathlib
import platform

import numba
import numpy as np

from . import substeps
from . import throughput_cases as cases
from . import throughput_training as training

IDS = ("macpherson_gym/McPherson-v1", "macpherson_gym/QuarterCar-v1")
SIZES = (1, 64, 1024, 8192)
DT_S = 0.01  # [s] control period of both envs


def _load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _single(quick: bool) -> list[str]:
    steps = 5_000 if quick else 20_000
    rates = {i: cases.single_env_rate(i, steps) for i in ("Pendulum-v1", *IDS)}
    lines = [
        "## Single env through `gym.make` (wrappers included, resets included)",
        "",
        "| env | steps/s | us/step | vs Pendulum-v1 | real-time factor |",
        "|---|---|---|---|---|",
    ]
    for env_id, rate in rates.items():
        lines.append(
            f"| {env_id} | {rate:,.0f} | {1e6 / rate:.1f} | "
            f"{rate / rates['Pendulum-v1']:.2f}x | {rate * DT_S:,.0f} |"
        )
    lines += [
        "",
        "Target: McPherson-v1 >= 2.0x Pendulum-v1. Real-time factor: simulated seconds "
        "(10 ms per step) per wall second.",
        "",
    ]
    lines += [
        "### Per-step breakdown [us]",
        "",
        "| part | " + " | ".join(IDS) + " |",
        "|---|" + "---|" * len(IDS),
    ]
    parts = {i: cases.step_breakdown(i, 5_000 if quick else 20_000) for i in IDS}
    for part in (
        "total",
        "wrappers",
        "env.step",
        "kernel",
        "action check",
        "observation",
        "info",
        "rest of step",
        "reset per step",
    ):
        lines.append(f"| {part} | " + " | ".join(f"{parts[i][part] * 1e6:.2f}" for i in IDS) + " |")
    lines += [
        "",
        "`total` is one step through `gym.make` inside an episode; `env.step` the "
        "unwrapped env's step, made of the kernel call (RK4, outputs, failure check, reward, "
        "observation; numba dispatch included), the action check, the float32 observation, "
        "the info dicts and the rest; `reset per step` the episode start (road synthesis) "
        "spread over the 1000 steps of an episode.",
        "",
    ]
    return lines


def _vector(quick: bool) -> list[str]:
    lines = [
        "## Vector env (`gym.make_vec`, native) against CartPole-v1's vector env",
        "",
        "| N | env | env-steps/s in episode | over whole episodes (autoresets) | us per batch "
        "step | of which infos | episode start (all N) [s] | road memory [MB] | CartPole-v1 "
        "env-steps/s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for n in SIZES:
        steps = max(20, min(200, 200_000 // n)) if not quick else max(10, min(100, 50_000 // n))
        cartpole = cases.cartpole_vector_rate(n, 4 * steps)
        for env_id in IDS:
            r = cases.vector_env_rates(env_id, n, steps)
            whole = "-" if quick and n > 64 else f"{training.episode_rate(env_id, n, {}):,.0f}"
            lines.append(
                f"| {n} | {env_id.split('/')[1]} | {r['rate']:,.0f} | {whole} | "
                f"{r['step'] * 1e6:,.0f} | {(r['step'] - r['step_arrays']) * 1e6:,.0f} | "
                f"{r['reset']:.2f} | {r['road_bytes'] / 1e6:,.0f} | {cartpole:,.0f} |"
            )
    lines += [
        "",
        "Target: McPherson-v1 >= 1 000 000 env-steps/s at N = 1024 over whole episodes. `in "
        "episode`: batch steps with no episode ending; `over whole episodes`: the 1001 batch "
        "steps of 1000-step episodes with the default distribution, every env starting its "
        "next episode (new random road, realised by FFT) on the last, best of 3; road memory: "
        'the realised roads (float64; `road_dtype="float32"` halves it).',
        "",
    ]
    return lines


def _training(quick: bool) -> list[str]:
    """The training distribution in the batched env, and SB3 PPO native against dummy."""
    env_id, n = IDS[0], 1024
    options = training.training_options()
    default = training.episode_rate(env_id, n, {}, 1 if quick else 3)
    rates = {
        "default distribution": default,
        "training distribution": training.episode_rate(
            env_id, n, {**options, "reward_normalization": "none"}, 1 if quick else 3
        ),  # fmt: skip
        "training distribution + passive normaliser": training.episode_rate(
            env_id, n, options, 1 if quick else 3
        ),
    }
    lines = [
        f"## Training on the batched env ({env_id}, N = {n}, whole episodes with autoresets)",
        "",
        "| episodes | env-steps/s | vs default |",
        "|---|---|---|",
        *(f"| {k} | {v:,.0f} | {v / default:.2f} |" for k, v in rates.items()),
        "",
        "Training distribution: `train/hyperparams/ppo.yml`'s (ISO A-D, events of 2-10 cm in "
        "30 % of the episodes, 5-30 m/s) on the v1 synthesis, as env options "
        "(`benchmarks/throughput_training.py`); the passive normaliser plays each new episode "
        'once with zero command (`reward_normalization="passive"`). Target >= 500 000.',
        "",
    ]
    passes = training.passive_pass_times(env_id)
    lines += [
        "### The passive normaliser, per episode",
        "",
        "| how | ms per episode |",
        "|---|---|",
        *(f"| {k} | {v * 1e3:.2f} |" for k, v in passes.items()),
        "",
    ]
    steps = 8192 if quick else 16384
    fps = training.ppo_rates(env_id, 8, steps)
    lines += [
        f"### SB3 PPO frames/s, 8 envs, `ppo.yml`'s settings and 64x64 network ({steps} steps)",
        "",
        "| vector env | frames/s | vs DummyVecEnv |",
        "|---|---|---|",
        *(f"| {k} | {v:,.0f} | {v / fps['DummyVecEnv']:.2f} |" for k, v in fps.items()),
        "",
        "`native`: `--vec native` (the batched env through the SB3 adapter, the wrappers as env "
        "options); `DummyVecEnv`: SB3's, of wrapped single envs. Both give the same rollouts "
        "and weights; PPO's 10 epochs of gradient steps per 8192 frames take most of the time.",
        "",
    ]
    return lines


def _ppo(quick: bool) -> list[str]:
    steps = 2048 if quick else 4096
    fps = {i: cases.ppo_frames_per_second(i, steps) for i in ("Pendulum-v1", IDS[0])}
    ratio = fps[IDS[0]] / fps["Pendulum-v1"]
    return [
        "## SB3 PPO training frames/s (defaults, 1 env, CPU)",
        "",
        "| env | frames/s | vs Pendulum-v1 |",
        "|---|---|---|",
        *(f"| {i} | {v:,.0f} | {v / fps['Pendulum-v1']:.0%} |" for i, v in fps.items()),
        "",
        f"Target: >= 90 % of Pendulum-v1 ({steps} steps each). Measured: {ratio:.0%}.",
        "",
    ]


def _start(quick: bool) -> list[str]:
    warm = min((cases.fresh_process() for _ in range(3)), key=lambda r: r["process wall"])
    lines = [
        "## Fresh process (numba kernels cached on disk)",
        "",
        "| phase | warm start [s] |" + ("" if quick else " first call, empty cache [s] |"),
        "|---|---|" + ("" if quick else "---|"),
    ]
    cold = None if quick else cases.fresh_process(cold=True, vector=True)
    for key in ("import", "gym.make", "reset", "first step", "process wall"):
        lines.append(
            f"| {key} | {warm[key]:.3f} |" + ("" if cold is None else f" {cold[key]:.2f} |")
        )
    if cold is not None:
        key = "vector env N=64 (parallel kernel)"
        lines.append(f"| {key} | - | {cold[key]:.2f} |")
    lines += [
        "",
        "Target: warm start (import, gym.make, reset, first step) under 1 s. `process "
        "wall` includes the interpreter's own start; most of a warm start is numba's "
        "initialisation (importing numba, and scipy.linalg for its BLAS check).",
        "",
    ]
    return lines


def _accuracy() -> list[str]:
    lines = [
        "## RK4 substep accuracy (5 cm bump at 20 m/s, bang-bang 3 kN, vs solve_ivp "
        "DOP853 rtol 1e-11)",
        "",
        "| case | substeps | body disp [m] | wheel disp [m] | body acc [m/s^2] |",
        "|---|---|---|---|---|",
    ]
    for row in substeps.table():
        lines.append(
            f"| {row['case']} | {row['substeps']} | {row['body_disp_m']:.1e} | "
            f"{row['wheel_disp_m']:.1e} | {row['body_acc_mps2']:.1e} |"
        )
    lines += ["", "The envs use 4 substeps per 10 ms (part of the v0 behaviour).", ""]
    return lines


def main(argv: list[str] | None = None) -> str:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter measurements")
    parser.add_argument(
        "--out",
        type=pathlib.Path,
        help="Markdown report (default: results/throughput.md; with --quick, which must not "
        "overwrite the committed results, runs/throughput-quick.md)",
    )
    args = parser.parse_args(argv)
    if args.out is None:
        args.out = pathlib.Path(
            "runs/throughput-quick.md" if args.quick else "results/throughput.md"
        )
    head = [
        "# Throughput",
        "",
        f"{datetime.date.today()}, {platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}, "
        f"numba {numba.__version__} (threads {numba.config.NUMBA_NUM_THREADS}), load average "
        f"at start {_load()}{' (--quick)' if args.quick else ''}.",
        "",
    ]
    sections = [_single, _vector, _training, _ppo, _start]
    lines = head
    for section in sections:
        part = section(args.quick)
        print("\n".join(part), flush=True)
        lines += part
    part = _accuracy()
    print("\n".join(part))
    lines += part + [f"Load average at the end: {_load()}.", ""]
    text = "\n".join(lines)
    out = args.out
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(f"wrote {out}")
    return text


if __name__ == "__main__":
    main()
