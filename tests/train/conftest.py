"""Fixtures of the training tests: tiny trained run folders, made once per session."""

from __future__ import annotations

import pathlib
import shutil

import pytest

#: a few hundred steps of tiny nets on 0.5 s episodes, one env, checkpoints and evaluations
TINY = {
    "ppo": "--env macpherson_gym/QuarterCar-v0 --timesteps 128 --params n_steps:64 batch_size:64",
    "sac": "--env macpherson_gym/McPherson-v0 --timesteps 120 --params learning_starts:50",
}
TINY_COMMON = (
    "--n-envs 1 --eval-episodes 1 --eval-freq 64 --checkpoint-freq 64 --no-progress".split()
)


def train_tiny(run: pathlib.Path, algo: str, *extra: str) -> pathlib.Path:
    """Train a tiny ``algo`` run into ``run`` (in this process) and return ``run``."""
    from train.train import main

    args = [*TINY[algo].split(), "policy_kwargs:dict(net_arch=[8])", *TINY_COMMON]
    main(["--algo", algo, "--run-dir", str(run), *args,
          "--env-kwargs", '{"duration_s": 0.5}', *extra])  # fmt: skip
    return run


@pytest.fixture(scope="session")
def tiny_runs(tmp_path_factory) -> dict[str, pathlib.Path]:
    """A finished tiny PPO run and a tiny SAC run; copy one (``copy_run``) to change it."""
    root = tmp_path_factory.mktemp("tiny_runs")
    return {algo: train_tiny(root / algo, algo) for algo in TINY}


@pytest.fixture
def copy_run(tmp_path):
    """``copy_run(run, name)``: a copy of a run folder in ``tmp_path`` (to damage or resume
    without touching the shared one)."""

    def copy(source: pathlib.Path, name: str) -> pathlib.Path:
        return pathlib.Path(shutil.copytree(source, tmp_path / name))

    return copy


@pytest.fixture
def one_error(capsys):
    """``one_error(call)``: run a CLI entry point that must fail; check exit status 2, one
    ``error:`` line on stderr and no traceback, and return that line."""

    def check(call) -> str:
        with pytest.raises(SystemExit) as exc:
            call()
        assert exc.value.code == 2
        err = capsys.readouterr().err
        assert "Traceback" not in err
        lines = [line for line in err.splitlines() if "error:" in line]
        assert len(lines) == 1, err
        return lines[0]

    return check
