"""Hyperparameter sweeps on Optuna, on one machine or many: ``python -m train.sweep``.

``create --study NAME --storage STORAGE --algo ALGO --env ID [--space FILE] [--trials N]
[--timesteps T] ...`` creates the study once: the search space (:mod:`train.sweep_space`,
default ``train/hyperparams/<algo>_space.yml``), the base hyperparameters (the algorithm's YAML
entry with ``--params`` on top), the per-trial budget, the global trial count, the
sampler and the pruner, all checked (the env and the model are built for the lowest and the
highest values of the space) before anything is written.

``work --study NAME --storage STORAGE [--seed S] [--runs-dir DIR] [--vec KIND]``, started any
number of times on any host, runs trials until the global count is reached
(:mod:`train.sweep_trial`: each a ``train.train`` run in ``DIR/trial_<number>``, default
``runs/sweeps/<study>/``). Each worker seeds its sampler with ``--seed``, or else with
``crc32("<host>:<pid>")``, so that workers never draw the same sequence; it prints its seed.

``best --study NAME --storage STORAGE`` prints the YAML entry to ship (the base entry with the
best complete trial's values) and that trial's run folder (and host).

STORAGE is a journal file on one machine, or a database URL, e.g.
``postgresql://user@host:5432/db``, for many (:mod:`train.sweep_storage`, which also says which
races are guarded and how). Errors are one ``error:`` line (exit status 2).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import pathlib
import socket
import sys
import zlib
from typing import Any

import yaml

from train import config as cfg
from train import sweep_space
from train import sweep_storage as storage_mod
from train.runs import fail, json_object

__all__ = ["worker_seed", "create_spec", "main"]

ALGOS = ("ppo", "sac")
DEFAULT_TRIALS = 20
DEFAULT_TIMESTEPS = 200_000
VEC_KINDS = ("dummy", "subproc", "native")  # train.envs.VEC_KINDS (which imports torch)
COMMANDS = {
    "create": "create the study once (search space, budgets, sampler, pruner)",
    "work": "run trials until the study's global count is reached (start any number)",
    "best": "print the best trial's YAML entry and its run folder",
}
MAX_FAILURES = 3  # failed trials in a row that stop a worker (a setting that cannot train)


def worker_seed(host: str | None = None, pid: int | None = None) -> int:
    """A worker's default sampler seed: ``crc32("<host>:<pid>")``.

    >>> worker_seed("node1", 42) == worker_seed("node1", 42) != worker_seed("node2", 42)
    True
    """
    host = socket.gethostname() if host is None else host
    pid = os.getpid() if pid is None else pid
    return zlib.crc32(f"{host}:{pid}".encode())


def _positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {value}")
    return value


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="python -m train.sweep", description="Hyperparameter sweeps on Optuna."
    )
    sub = p.add_subparsers(dest="command", required=True)
    commands = {name: sub.add_parser(name, help=text) for name, text in COMMANDS.items()}
    for q in commands.values():
        q.add_argument("--study", required=True, help="study name")
        q.add_argument("--storage", required=True, help="journal file, or a database URL")
    c = commands["create"]
    c.add_argument("--algo", required=True, choices=ALGOS)
    c.add_argument("--env", required=True, help="full env id")
    c.add_argument("--space", type=pathlib.Path, help="search space YAML (default: shipped)")
    c.add_argument(
        "--trials",
        type=_positive,
        default=DEFAULT_TRIALS,
        help="trials over all workers (default 20)",
    )
    c.add_argument(
        "--timesteps",
        type=_positive,
        help="per-trial budget (default 200000, or the YAML's n_timesteps if smaller)",
    )
    c.add_argument("--eval-freq", type=_positive, help="timesteps between evaluations "
                   "(intermediate values; default a fifth of --timesteps)")  # fmt: skip
    c.add_argument("--eval-episodes", type=_positive, default=10, help="fixed training-"
                   "distribution episodes of each evaluation (default 10)")  # fmt: skip
    c.add_argument("--seed", type=int, default=0, help="run seed of every trial (default 0)")
    c.add_argument("--env-kwargs", type=json_object, default={}, help="env options (JSON)")
    c.add_argument("--params", nargs="+", default=[], metavar="KEY:VALUE",
                   help="fixed overrides of the base entry, as train.train's")  # fmt: skip
    c.add_argument("--hyperparams", type=pathlib.Path, help="base YAML (default: shipped)")
    c.add_argument("--sampler", choices=storage_mod.SAMPLERS, default="tpe", help="default tpe")
    c.add_argument("--startup-trials", type=int, default=5, help="random trials before TPE, "
                   "and trials before median pruning (default 5)")  # fmt: skip
    c.add_argument("--pruner", choices=storage_mod.PRUNERS, default="median", help="default median")
    c.add_argument("--warmup-steps", type=int, help="timesteps before pruning (default: "
                   "a third of --timesteps)")  # fmt: skip
    c.add_argument("--threshold", type=float, help="--pruner threshold: prune above this cost")
    w = commands["work"]
    w.add_argument("--seed", type=int, help="sampler seed (default crc32('<host>:<pid>'))")
    w.add_argument("--runs-dir", type=pathlib.Path, help="default runs/sweeps/<study>")
    w.add_argument("--vec", choices=VEC_KINDS, help="train.train's --vec (default: its own)")
    return p.parse_args(argv)


def _end(p: sweep_space.Param, end: int) -> Any:
    """The first (``end`` 0) or last (-1) value of a dimension of the space."""
    if p.kind == "categorical":
        return p.choices[end]
    value = (p.low, p.high)[end]
    return int(value) if p.kind == "int" else value  # type: ignore[arg-type]


def create_spec(args: argparse.Namespace) -> dict[str, Any]:
    """The study's settings from ``create``'s arguments, checked by building what a trial
    builds (env, wrappers, model) at the space's lowest and highest values."""
    from train.train import ALGOS as ALGO_CLASSES
    from train.train import check_setup

    algo_class = ALGO_CLASSES[args.algo]
    space_file = args.space or sweep_space.space_path(args.algo)
    space = sweep_space.check_space(algo_class, sweep_space.load_space(space_file))
    entry = cfg.load_hyperparams(args.algo, args.env, args.hyperparams)
    entry.update(cfg.parse_overrides(args.params))
    if args.timesteps is None:
        args.timesteps = min(
            DEFAULT_TIMESTEPS, int(float(entry.get("n_timesteps", DEFAULT_TIMESTEPS)))
        )
    for end in (0, -1):
        values = {n: _end(p, end) for n, p in space.items()}
        hp = cfg.resolve(algo_class, sweep_space.apply(entry, values))
        config = {"env_id": args.env, "algo": args.algo, "env_kwargs": args.env_kwargs,
                  "seed": int(values.get("seed", args.seed))}  # fmt: skip
        check_setup(config, hp, "native", new=True)  # wrapped envs, batched env, model
    eval_freq = args.eval_freq or max(args.timesteps // 5, 1)
    if args.pruner == "threshold" and args.threshold is None:
        raise ValueError("--pruner threshold needs --threshold (the cost above which to prune)")
    warmup = args.timesteps // 3 if args.warmup_steps is None else args.warmup_steps
    if warmup < 0 or args.startup_trials < 0:
        raise ValueError("--warmup-steps and --startup-trials must be in [0, inf)")
    return {
        "algo": args.algo,
        "env_id": args.env,
        "entry": json.loads(json.dumps(entry)),  # plain JSON data, as the storage keeps it
        "space": {n: dataclasses.asdict(p) for n, p in space.items()},
        "space_file": str(space_file),
        "trials": args.trials,
        "timesteps": args.timesteps,
        "eval_freq": eval_freq,
        "eval_episodes": args.eval_episodes,
        "seed": args.seed,
        "env_kwargs": args.env_kwargs,
        "sampler": {"name": args.sampler, "startup_trials": args.startup_trials},
        "pruner": {
            "name": args.pruner,
            "startup_trials": args.startup_trials,
            "warmup_steps": warmup,
            "threshold": args.threshold,
        },  # fmt: skip
    }


def create(args: argparse.Namespace) -> None:
    spec = create_spec(args)
    storage_mod.create(storage_mod.open_storage(args.storage, new=True), args.study, spec)
    print(f"study {args.study}: {spec['trials']} trials of {spec['timesteps']} timesteps, "
          f"{args.algo} on {args.env}; start workers with: python -m train.sweep work "
          f"--study {args.study} --storage {storage_mod.safe_url(args.storage)}")  # fmt: skip


def work(args: argparse.Namespace) -> None:
    from train import sweep_trial

    storage = storage_mod.open_storage(args.storage)
    _, spec = storage_mod.load(storage, args.study)
    seed = worker_seed() if args.seed is None else args.seed
    sampler = storage_mod.make_sampler(spec, seed)
    study, spec = storage_mod.load(storage, args.study, sampler, storage_mod.make_pruner(spec))
    runs_root = args.runs_dir or pathlib.Path("runs") / "sweeps" / args.study
    worker = f"{socket.gethostname()}:{os.getpid()}"
    print(f"worker {worker}: sampler seed {seed}, run folders in {runs_root}", flush=True)
    done = failures = 0
    while (trial := storage_mod.ask_within_budget(study, spec["trials"])) is not None:
        record = sweep_trial.run_trial(study, trial, spec, runs_root, vec=args.vec, worker=worker)
        value = f", cost {record['value']:.4g}" if "value" in record else ""
        print(f"trial {trial.number}: {record['state']}{value} ({record['run_dir']})", flush=True)
        done += 1
        failures = failures + 1 if record["state"] == "failed" else 0
        if failures >= MAX_FAILURES:
            raise ValueError(
                f"{failures} trials in a row failed, the last with: {record['error']} "
                f"(see {record['run_dir']}/train.log)"
            )
    print(f"study {args.study}: the budget of {spec['trials']} trials is taken "
          f"(this worker ran {done})")  # fmt: skip


def best(args: argparse.Namespace) -> None:
    from optuna.trial import TrialState

    study, spec = storage_mod.load(storage_mod.open_storage(args.storage), args.study)
    if not study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,)):
        raise ValueError(f"study {args.study!r} has no complete trial yet")
    trial = study.best_trial
    values = trial.user_attrs["values"]
    entry = sweep_space.apply(spec["entry"], values)
    seed = values.get("seed", spec["seed"])
    run_dir, worker = trial.user_attrs["run_dir"], trial.user_attrs["worker"]
    print(f"# study {args.study}: best of {len(study.trials)} trials is trial {trial.number}, "
          f"cost {trial.value:.6g}\n# (mean over the {spec['eval_episodes']} training-"
          f"distribution evaluation episodes, {spec['timesteps']} timesteps, seed {seed})\n"
          f"# sampled: {json.dumps(values)}")  # fmt: skip
    print(yaml.safe_dump({spec["env_id"]: entry}, sort_keys=False, default_flow_style=None), end="")
    print(f"# run folder: {run_dir} (on {worker.rpartition(':')[0]})")


def main(argv: list[str] | None = None) -> None:
    """Entry point of ``python -m train.sweep``; an error is one ``error:`` line (status 2)."""
    args = parse_args(sys.argv[1:] if argv is None else list(argv))
    try:
        {"create": create, "work": work, "best": best}[args.command](args)
    except (OSError, ValueError, NotImplementedError) as exc:
        fail(exc)
    except KeyboardInterrupt:
        raise SystemExit(130) from None


if __name__ == "__main__":
    main()
