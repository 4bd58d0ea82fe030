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
line that trained it, one per line), ``segments.json`` (the timesteps each training session
started from), ``metrics.json``, ``model.zip``, ``vecnormalize.pkl`` (for resuming) and
``vecnormalize.npz`` (the same statistics as plain arrays, for export), ``policy.npz`` (the
torch-free export), ``monitor/`` (training episodes, SB3 monitor CSV), ``eval/`` and
``checkpoints/`` (see :mod:`train.callbacks`) and ``tb/`` (TensorBoard).

Everything (hyperparameters, env options, wrappers, a first reset, the model) is built once
before the run folder is created. ``--resume`` continues from the newest intact checkpoint
(skipping broken ones, with a message), or from the start if none was written yet; the
session's seeds (see :mod:`train.envs`) depend only on the timesteps it starts from, not on
failed attempts. Errors are one ``error:`` line (exit status 2).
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
from functools import partial
from typing import Any

import gymnasium as gym
import stable_baselines3 as sb3
import torch
import yaml
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

import macpherson_gym
from macpherson_gym.agents import shipped_policy_path
from train import callbacks as cb
from train import config as cfg
from train import envs, runs
from train.export import action_scale_of, export_policy
from train.policies import policy_class
from train.residual import residual_arrays

__all__ = ["ALGOS", "ENV_IDS", "default_run_dir", "main"]

ALGOS: dict[str, type[BaseAlgorithm]] = {"ppo": PPO, "sac": SAC}
ENV_IDS = tuple(macpherson_gym.versions.ENV_IDS)  # every id; hyperparameters per id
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
        "--env-kwargs",
        type=runs.json_object,
        help="env options as a JSON object, e.g. '{\"preview\": 50}'; road or speed are "
        "refused while the YAML's RoadDistribution env_wrapper sets them (it would override "
        "them at every reset): add --params env_wrapper:None, or use another --hyperparams",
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
    p.add_argument(
        "--resume",
        type=pathlib.Path,
        help="run folder or checkpoint .zip to continue (from the start if it has no checkpoint "
        "yet). This unpickles the run's model, statistics and replay buffer, which can run any "
        "code: never resume a run folder you did not make",
    )
    p.add_argument(
        "--eval-freq", type=int, default=20_000, help="timesteps between evaluations (0: none)"
    )
    p.add_argument("--eval-episodes", type=int, help="fixed evaluation episodes (default 20)")
    p.add_argument(
        "--checkpoint-freq", type=int, default=100_000, help="timesteps between checkpoints"
    )
    p.add_argument(
        "--vec",
        choices=envs.VEC_KINDS,
        default="native",
        help="vector env of the training envs (default native: the batched env, one compiled "
        "call per step, with the env_wrapper entries as env options: the same rollouts and "
        "weights as dummy, SB3's DummyVecEnv of wrapped envs)",
    )
    p.add_argument(
        "--threads", type=int, default=1, help="torch threads (1 is fastest for small nets)"
    )
    p.add_argument(
        "--export",
        help="also write the exported policy here ('shipped': macpherson_gym/agents/policies/)",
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


def check_setup(
    config: dict[str, Any], hp: cfg.Hyperparams, vec: str, *, new: bool
) -> tuple[dict, dict]:
    """Build what training builds, writing no file, and return the env's spaces
    (:func:`train.runs.spaces_of`) and its config as plain data (``EnvConfig.to_dict``).

    The env with its options and wrappers, and a first reset; for a ``new`` run also the
    vector env with its normalisation and the model, and the refusal of env options that a
    :class:`~macpherson_gym.wrappers.RoadDistribution` wrapper would override.

    Raises
    ------
    ValueError
        (:class:`train.runs.RunError` among them) on any invalid setting.
    NotImplementedError
        If ``vec`` is ``"native"`` and the library has no batched SB3 vector env.
    """
    from macpherson_gym.wrappers import RoadDistribution

    env_id, env_kwargs = config["env_id"], config["env_kwargs"]
    if "action_scale" in env_kwargs:  # the exported policy must hold it: a wrapper's
        raise runs.RunError("--env-kwargs action_scale: give it as the ActionScale env_wrapper")
    try:
        env = envs.make_env(env_id, env_kwargs, hp.env_wrappers)  # the wrappers' own checks
        if vec == "native":
            native = {**env_kwargs, **envs.native_options(hp.env_wrappers)}
            envs.native_vec_env(env_id, 1, native).close()
        env.reset(seed=envs.train_seed(config["seed"], hp.n_envs))
        spaces = runs.spaces_of(env)
        env_config = env.unwrapped.config.to_dict()
        layer: Any = env
        while new and isinstance(layer, gym.Wrapper):
            clash = sorted(set(getattr(layer, "options", {})) & set(env_kwargs))
            if isinstance(layer, RoadDistribution) and clash:
                raise runs.RunError(
                    f"env options {clash} would be overridden at every reset by the "
                    "RoadDistribution env_wrapper of the hyperparameters: drop them, or add "
                    "--params env_wrapper:None (or use another --hyperparams file)"
                )
            layer = layer.env
        if new:  # the model on n_envs envs, as training builds it
            more = [partial(envs.make_env, env_id, env_kwargs, hp.env_wrappers)] * (hp.n_envs - 1)
            venv = envs.normalize(
                DummyVecEnv([lambda: env, *more]), hp.normalize, None, training=True
            )
            policy = policy_class(config["algo"], hp.policy)
            ALGOS[config["algo"]](policy, venv, device="cpu", verbose=0, **hp.algo_kwargs)
        env.close()
    except (TypeError, AssertionError) as exc:  # a wrapper's or SB3's check of its arguments
        raise runs.RunError(f"invalid settings: {exc}") from exc
    return spaces, env_config


def new_run(args: argparse.Namespace) -> tuple[pathlib.Path, dict[str, Any]]:
    """Run folder and config of a new run (refusing to overwrite an existing one), written
    only after :func:`check_setup` has built everything once."""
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
    hp = cfg.resolve(ALGOS[args.algo], raw)  # fail early on bad hyperparameters
    run_dir = args.run_dir or default_run_dir(args.env, args.algo, seed, args.env_kwargs)
    if (run_dir / "config.yml").exists():
        raise runs.RunError(
            f"{run_dir} already holds a run: --resume {run_dir}, or another --run-dir"
        )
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
    config["spaces"], config["env_config"] = check_setup(config, hp, args.vec, new=True)
    text = yaml.safe_dump(config, sort_keys=False)
    run_dir.mkdir(parents=True, exist_ok=True)
    (run_dir / "config.yml").write_text(text)
    return run_dir, config


def checkpoint_problem(path: pathlib.Path, hp: cfg.Hyperparams, off_policy: bool) -> str | None:
    """Why a model file cannot be resumed from (a corrupt zip, a missing companion), or None."""
    try:
        runs.zip_data(path)
    except runs.RunError as exc:
        return str(exc)
    stats, replay = cb.companions(path)
    if hp.normalize is not None and not stats.is_file():
        return f"{stats.name} is missing beside it"
    if off_policy and (replay is None or not replay.is_file()):
        return "no replay buffer beside it (resume from a checkpoint)"
    return None


def resume_point(
    resume: pathlib.Path, run_dir: pathlib.Path, hp: cfg.Hyperparams, algo: str
) -> pathlib.Path | None:
    """The model file to resume from: ``resume`` if it is one, else the newest intact
    checkpoint of the run (a broken one is skipped with a message); None: none written yet."""
    off_policy = issubclass(ALGOS[algo], OffPolicyAlgorithm)
    if resume.is_file():
        problem = checkpoint_problem(resume, hp, off_policy)
        if problem is not None:
            raise runs.RunError(f"cannot resume from {resume}: {problem}")
        return resume
    found = cb.checkpoints(run_dir / "checkpoints")
    for path in found:
        problem = checkpoint_problem(path, hp, off_policy)
        if problem is None:
            return path
        print(f"skipping checkpoint {path}: {problem}", file=sys.stderr)
    if found:
        raise runs.RunError(f"{run_dir}: none of its {len(found)} checkpoints is intact")
    return None


def session_segment(run_dir: pathlib.Path, start: int) -> int:
    """Index of a training session that starts at ``start`` timesteps, recorded in the run's
    ``segments.json``: the number of distinct recorded starts below ``start``.

    It depends only on the progress the session resumes from, so a failed attempt (which
    started from the same checkpoint) does not shift the seeds of the next one. A run from
    before ``segments.json`` counts one earlier session per line of ``command.txt``.
    """
    path = run_dir / "segments.json"
    if path.is_file():
        try:
            starts = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise runs.RunError(f"{path} is not JSON: {exc}") from exc
        if not (isinstance(starts, list) and all(isinstance(s, int) for s in starts)):
            raise runs.RunError(f"{path} must be a list of timesteps")
    else:
        command_file = run_dir / "command.txt"
        lines = command_file.read_text().splitlines() if command_file.is_file() else []
        starts = list(range(-len(lines), 0))  # their starts were not recorded: all earlier
    path.write_text(json.dumps(sorted({*starts, start})) + "\n")
    return len({s for s in starts if s < start})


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
            policy_class(config["algo"], hp.policy),
            venv,
            seed=config["seed"],
            tensorboard_log=tb,
            device="cpu",
            verbose=0,
            **hp.algo_kwargs,
        )
    replay = cb.companions(checkpoint)[1]
    try:
        model = algo.load(str(checkpoint), env=venv, tensorboard_log=tb, device="cpu")
        if isinstance(model, OffPolicyAlgorithm) and replay is not None:
            model.load_replay_buffer(str(replay))
    except Exception as exc:  # a corrupt pickle in the checkpoint or its replay buffer
        raise runs.RunError(f"cannot load {checkpoint}: {exc!r}") from exc
    return model


def rounding_note(model: BaseAlgorithm, start: int, total: int) -> str | None:
    """A line saying that training to ``total`` timesteps from ``start`` stops later, at the
    end of the rollout that reaches it (PPO: ``n_steps`` x ``n_envs``; SAC: ``train_freq``
    steps x ``n_envs``), or None if it stops at ``total``."""
    from stable_baselines3.common.type_aliases import TrainFreq, TrainFrequencyUnit

    n_envs = model.n_envs
    freq = getattr(model, "train_freq", None)
    if isinstance(model, PPO):
        chunk, what = model.n_steps * n_envs, f"n_steps x n_envs = {model.n_steps} x {n_envs}"
    elif isinstance(freq, TrainFreq) and freq.unit == TrainFrequencyUnit.STEP:
        chunk = freq.frequency * n_envs
        what = f"train_freq x n_envs = {freq.frequency} x {n_envs}"
    else:
        return None
    end = start + -(-(total - start) // chunk) * chunk
    if total <= start or end == total:
        return None
    name = type(model).__name__
    return (
        f"note: {name} trains in rollouts of {what} = {chunk} timesteps, so the budget of "
        f"{total} timesteps trains to {end}"
    )


def train(args: argparse.Namespace, command: str) -> dict[str, Any]:
    """Create or resume the run, train, save, export and write ``metrics.json``."""
    if args.resume is not None:
        run_dir = runs.find_run_dir(args.resume)
        config = runs.read_config(run_dir)
        hp = cfg.resolve(ALGOS[config["algo"]], config["hyperparams"])
        spaces, env_config = check_setup(config, hp, args.vec, new=False)
        if config.get("spaces") not in (None, spaces):
            raise runs.RunError(
                f"the env no longer matches {run_dir / 'config.yml'}: spaces {spaces} != "
                f"recorded {config['spaces']} (resume needs the env the run was trained on)"
            )
        runs.check_env_config(config, env_config, run_dir)
        checkpoint = resume_point(args.resume, run_dir, hp, config["algo"])
    else:
        (run_dir, config), checkpoint = new_run(args), None
        hp = cfg.resolve(ALGOS[config["algo"]], config["hyperparams"])
    start = runs.zip_data(checkpoint)["num_timesteps"] if checkpoint is not None else 0
    segment = session_segment(run_dir, start)
    command_file = run_dir / "command.txt"
    with open(command_file, "a") as f:
        f.write(command + "\n")
    how = f"resuming {checkpoint} ({start} timesteps)" if checkpoint else "from the start"
    print(f"run folder: {run_dir} ({how})", flush=True)
    torch.set_num_threads(args.threads)
    env_id, env_kwargs, seeds = config["env_id"], config["env_kwargs"], config["eval_seeds"]
    stats = cb.companions(checkpoint)[0] if checkpoint is not None else None
    venv = envs.make_train_env(
        env_id,
        hp.n_envs,
        env_kwargs,
        run_dir / "monitor" / f"train_{segment}",
        args.vec,
        hp.env_wrappers,
    )
    venv = envs.normalize(venv, hp.normalize, stats, training=True)
    eval_env = envs.normalize(
        envs.make_eval_env(env_id, env_kwargs, seeds, hp.env_wrappers),
        hp.normalize,
        None,
        training=False,
    )
    model = build_model(config, run_dir, venv, checkpoint, hp)
    if checkpoint is not None:
        model.set_random_seed(config["seed"] + segment)
    venv.seed(envs.train_seed(config["seed"], hp.n_envs, segment))

    evaluation = cb.FixedEpisodesEval(
        eval_env, run_dir / "eval", config["eval_freq"], len(seeds), start
    )
    checkpoints = cb.ResumableCheckpoint(
        run_dir / "checkpoints", config["checkpoint_freq"], hp.n_envs
    )
    total = args.timesteps if args.timesteps is not None else hp.n_timesteps
    note = rounding_note(model, start, total)
    if note is not None:
        print(note, flush=True)
    t0 = time.perf_counter()
    if total > start:
        try:
            model.learn(
                total - start,
                callback=[evaluation, checkpoints],
                tb_log_name=config["algo"],
                reset_num_timesteps=checkpoint is None,
                progress_bar=not args.no_progress,
            )
        except KeyboardInterrupt:
            print(
                f"interrupted: python -m train.train --resume {run_dir} continues it from "
                "its newest checkpoint (or from the start)",
                file=sys.stderr,
            )
            raise
    elapsed = time.perf_counter() - t0
    checkpoints.save_now()
    model.save(run_dir / "model.zip")
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:
        cb.save_vecnormalize(vec_normalize, run_dir / "vecnormalize.pkl")
    commands = command_file.read_text().strip().replace("\n", " && ")
    policy = export_policy(
        model,
        vec_normalize,
        run_dir / "policy.npz",
        env_id=env_id,
        env_kwargs=env_kwargs,
        command=commands,
        action_scale=action_scale_of(hp.env_wrappers),
        residual=residual_arrays(env_id, env_kwargs, hp.env_wrappers),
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
        "steps_per_s": round(trained / elapsed, 1) if elapsed > 0 else 0.0,
    }
    metrics = envs.run_metrics(run_dir, config, session)
    (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    print(f"run folder: {run_dir} ({model.num_timesteps} timesteps, policy {policy})")
    return metrics


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Entry point of ``python -m train.train``; returns the final metrics.

    An error is one ``error:`` line on stderr and exit status 2; an interrupt exits with 130.
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parse_args(argv)
    try:
        metrics = train(args, "python -m train.train " + shlex.join(argv))
    except (OSError, ValueError, NotImplementedError) as exc:
        runs.fail(exc)
    except KeyboardInterrupt:
        raise SystemExit(130) from None
    print(
        json.dumps(
            {k: metrics[k] for k in ("timesteps", "steps_per_s", "eval_cost_mean", "levels")}
        )
    )
    return metrics


if __name__ == "__main__":
    main()
