"""Train PPO or SAC with Stable-Baselines3 on a macpherson-gym env, into a run folder.

``python -m train.train --algo {ppo,sac} --env ENV_ID [--timesteps N] [--seed S] [--n-envs K]
[--env-kwargs JSON] [--params key:value ...] [--run-dir DIR] [--resume CHECKPOINT_OR_RUN_DIR]
[--eval-freq N] [--eval-episodes N] [--checkpoint-freq N] [--vec {dummy,subproc,native}]
[--export PATH|shipped]``

Hyperparameters come from ``train/hyperparams/<algo>.yml`` (rl-zoo3's format, see
:mod:`train.config`), with ``--n-envs``, ``--timesteps``, ``--env-kwargs`` and ``--params``
on top. The run folder (default ``runs/<env>_<algo>_s<seed>/``, env options tagged before the
seed, e.g. ``runs/mcpherson_v0_ppo_preview50_s0``) holds ``config.yml`` (the
resolved hyperparameters and settings; a resume reads them back), ``command.txt`` (every command
line that trained it, one per line), ``metrics.json``, ``model.zip``, ``vecnormalize.pkl``,
``policy.npz`` (the torch-free export), ``monitor/`` (training episodes, SB3 monitor CSV),
``eval/`` and ``checkpoints/`` (see :mod:`train.callbacks`) and ``tb/`` (TensorBoard).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import re
import shlex
import shutil
import sys
import time
from typing import Any

import gymnasium as gym
import stable_baselines3 as sb3
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecEnv

import macpherson_gym
from agents import shipped_policy_path
from train import callbacks as cb
from train import config as cfg
from train import envs
from train.export import ExportError, action_scale_of, export_policy, find_run_dir

__all__ = ["ALGOS", "ENV_IDS", "default_run_dir", "main"]

ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC}
ENV_IDS = tuple(macpherson_gym._ENVS)
FIXED_ON_RESUME = "algo env seed n_envs env_kwargs params hyperparams run_dir eval_episodes".split()


def default_run_dir(
    env_id: str, algo: str, seed: int, env_kwargs: dict | None = None
) -> pathlib.Path:
    """``runs/<env>_<algo>[_<option><value>...]_s<seed>``, e.g. ``runs/mcpherson_v0_ppo_s0``.

    The tags are the command line's ``--env-kwargs`` (the YAML's own ``env_kwargs`` are the
    default training setting and add none); an option with a list or dict value adds its name.

    >>> default_run_dir("macpherson_gym/McPherson-v0", "sac", 2, {"preview": 50}).as_posix()
    'runs/mcpherson_v0_sac_preview50_s2'
    """
    short = env_id.split("/")[-1].replace("-", "_").lower()
    tags = "".join(
        f"_{k}" if isinstance(v, (dict, list, tuple)) else f"_{k}{v}"
        for k, v in sorted((env_kwargs or {}).items())
    )
    tags = re.sub(r"[^A-Za-z0-9_.-]", "", tags)
    return pathlib.Path("runs") / f"{short}_{algo}{tags}_s{seed}"


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="python -m train.train", description=__doc__.splitlines()[0])
    p.add_argument("--algo", choices=sorted(ALGOS))
    p.add_argument("--env", choices=ENV_IDS, help="full env id")
    p.add_argument("--timesteps", type=int, help="total budget (default: the YAML's n_timesteps)")
    p.add_argument("--seed", type=int, help="run seed (default 0)")
    p.add_argument("--n-envs", type=int, help="parallel training envs (default: the YAML's)")
    p.add_argument(
        "--env-kwargs", type=json.loads, help="env options as JSON, e.g. '{\"preview\": 50}'"
    )
    p.add_argument(
        "--params",
        nargs="+",
        default=None,
        metavar="KEY:VALUE",
        help="hyperparameter overrides as rl-zoo3's --hyperparams, e.g. n_steps:256",
    )
    p.add_argument(
        "--hyperparams", type=pathlib.Path, help="YAML file (default train/hyperparams/ALGO.yml)"
    )
    p.add_argument("--run-dir", type=pathlib.Path)
    p.add_argument("--resume", type=pathlib.Path, help="run folder or checkpoint .zip to continue")
    p.add_argument(
        "--eval-freq", type=int, default=20_000, help="timesteps between evaluations (0: none)"
    )
    p.add_argument("--eval-episodes", type=int, help="fixed evaluation episodes (default 20)")
    p.add_argument(
        "--checkpoint-freq", type=int, default=100_000, help="timesteps between checkpoints"
    )
    p.add_argument(
        "--vec", choices=envs.VEC_KINDS, default="dummy",
        help="vector env of the training envs (native: the batched env, which takes no "
        "env_wrapper; add --params env_wrapper:None)",
    )
    p.add_argument(
        "--threads", type=int, default=1, help="torch threads (1 is fastest for small nets)"
    )
    p.add_argument(
        "--export", help="also write the exported policy here ('shipped': agents/policies/)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    args = p.parse_args(argv)
    if args.resume is None and (args.algo is None or args.env is None):
        p.error("--algo and --env are required (unless --resume)")
    if args.resume is not None:
        given = [
            f"--{k.replace('_', '-')}" for k in FIXED_ON_RESUME if getattr(args, k) is not None
        ]
        if given:
            p.error(
                f"{', '.join(given)} cannot change on --resume (the run's config.yml holds them)"
            )
    return args


def new_run(args: argparse.Namespace) -> tuple[pathlib.Path, dict[str, Any]]:
    """Run folder and config of a new run (refusing to overwrite an existing one)."""
    seed = 0 if args.seed is None else args.seed
    envs.train_seed(seed)  # validates the seed range
    raw = cfg.load_hyperparams(args.algo, args.env, args.hyperparams)
    raw.update(cfg.parse_overrides(args.params or []))
    if args.n_envs is not None:
        raw["n_envs"] = args.n_envs
    if args.timesteps is not None:
        raw["n_timesteps"] = args.timesteps
    env_kwargs = dict(raw.get("env_kwargs") or {}, **(args.env_kwargs or {}))
    if env_kwargs:
        raw["env_kwargs"] = dict(env_kwargs)
    cfg.resolve(ALGOS[args.algo], raw)  # fail early on bad hyperparameters
    gym.make(args.env, **env_kwargs).close()  # and on bad env options
    run_dir = args.run_dir or default_run_dir(args.env, args.algo, seed, args.env_kwargs)
    if (run_dir / "config.yml").exists():
        raise SystemExit(f"{run_dir} already holds a run: --resume {run_dir}, or another --run-dir")
    n_eval = 20 if args.eval_episodes is None else args.eval_episodes
    config = {
        "env_id": args.env,
        "algo": args.algo,
        "seed": seed,
        "env_kwargs": env_kwargs,
        "eval_seeds": envs.eval_seeds(n_eval),
        "eval_freq": args.eval_freq,
        "checkpoint_freq": args.checkpoint_freq,
        "hyperparams": raw,
        "versions": {
            "macpherson_gym": macpherson_gym.__version__,
            "stable_baselines3": sb3.__version__,
            "torch": str(torch.__version__),
            "gymnasium": gym.__version__,
        },
    }
    text = yaml.safe_dump(config, sort_keys=False)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yml").write_text(text)
    return run_dir, config


def build_model(
    config: dict[str, Any],
    run_dir: pathlib.Path,
    venv: VecEnv,
    checkpoint: pathlib.Path | None,
    hp: cfg.Hyperparams,
) -> BaseAlgorithm:
    """A new model, or the checkpoint's (with its replay buffer), on ``venv``."""
    algo = ALGOS[config["algo"]]
    tb = str(run_dir / "tb")
    if checkpoint is None:
        return algo(
            hp.policy,
            venv,
            seed=config["seed"],
            tensorboard_log=tb,
            device="cpu",
            verbose=0,
            **hp.algo_kwargs,
        )
    model = algo.load(str(checkpoint), env=venv, tensorboard_log=tb, device="cpu")
    replay = cb.companions(checkpoint)[1]
    if isinstance(model, OffPolicyAlgorithm):
        if replay is None or not replay.is_file():
            raise SystemExit(f"{checkpoint}: no replay buffer beside it; resume from a checkpoint")
        model.load_replay_buffer(str(replay))
    return model


def train(args: argparse.Namespace, command: str) -> dict[str, Any]:
    """Create or resume the run, train, save, export and write ``metrics.json``."""
    if args.resume is not None:
        run_dir = find_run_dir(args.resume)
        checkpoint = (
            args.resume if args.resume.is_file() else cb.latest_checkpoint(run_dir / "checkpoints")
        )
        if checkpoint is None:
            raise SystemExit(f"{run_dir}: no checkpoint to resume from")
        config = yaml.safe_load((run_dir / "config.yml").read_text())
    else:
        (run_dir, config), checkpoint = new_run(args), None
    command_file = run_dir / "command.txt"
    segment = len(command_file.read_text().splitlines()) if command_file.is_file() else 0
    with open(command_file, "a") as f:
        f.write(command + "\n")
    torch.set_num_threads(args.threads)
    hp = cfg.resolve(ALGOS[config["algo"]], config["hyperparams"])
    env_id, env_kwargs, seeds = config["env_id"], config["env_kwargs"], config["eval_seeds"]
    stats = cb.companions(checkpoint)[0] if checkpoint is not None else None
    venv = envs.make_train_env(
        env_id, hp.n_envs, env_kwargs, run_dir / "monitor" / f"train_{segment}", args.vec,
        hp.env_wrappers,
    )  # fmt: skip
    venv = envs.normalize(venv, hp.normalize, stats, training=True)
    eval_env = envs.normalize(
        envs.make_eval_env(env_id, env_kwargs, seeds, hp.env_wrappers), hp.normalize, None,
        training=False,
    )
    model = build_model(config, run_dir, venv, checkpoint, hp)
    if checkpoint is not None:
        model.set_random_seed(config["seed"] + segment)
    venv.seed(envs.train_seed(config["seed"], hp.n_envs, segment))

    evaluation = cb.FixedEpisodesEval(eval_env, run_dir / "eval", config["eval_freq"], len(seeds))
    checkpoints = cb.ResumableCheckpoint(
        run_dir / "checkpoints", config["checkpoint_freq"], hp.n_envs
    )
    total = args.timesteps if args.timesteps is not None else hp.n_timesteps
    start, t0 = model.num_timesteps, time.perf_counter()
    if total > start:
        model.learn(
            total - start,
            callback=[evaluation, checkpoints],
            tb_log_name=config["algo"],
            reset_num_timesteps=checkpoint is None,
            progress_bar=not args.no_progress,
        )
    elapsed = time.perf_counter() - t0
    checkpoints.save_now()
    model.save(run_dir / "model.zip")
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:
        vec_normalize.save(str(run_dir / "vecnormalize.pkl"))
    commands = command_file.read_text().strip().replace("\n", " && ")
    policy = export_policy(
        model,
        vec_normalize,
        run_dir / "policy.npz",
        env_id=env_id,
        env_kwargs=env_kwargs,
        command=commands,
        action_scale=action_scale_of(hp.env_wrappers),
    )
    if args.export:
        out = (
            shipped_policy_path(env_id, config["algo"]) if args.export == "shipped" else args.export
        )
        pathlib.Path(out).parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(policy, out)
    venv.close()
    trained = model.num_timesteps - start
    session = {
        "timesteps": model.num_timesteps,
        "trained_this_session": trained,
        "wall_time_s": round(elapsed, 2),
        "steps_per_s": round(trained / elapsed, 1),
    }
    metrics = envs.run_metrics(run_dir, config, session)
    (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    return metrics


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Entry point of ``python -m train.train``; returns the final metrics."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_args(argv)
    try:
        metrics = train(args, "python -m train.train " + shlex.join(argv))
    except (ValueError, NotImplementedError, FileNotFoundError, ExportError) as exc:
        raise SystemExit(f"error: {exc}") from exc
    print(
        json.dumps(
            {k: metrics[k] for k in ("timesteps", "steps_per_s", "eval_cost_mean", "levels")}
        )
    )
    return metrics


if __name__ == "__main__":
    main()
