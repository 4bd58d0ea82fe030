"""Where a sweep lives: Optuna storages, the study's settings, and the global trial budget.

STORAGE is a journal file (a path: Optuna's ``JournalFileBackend``, appends under a file lock,
for workers on one machine) or an SQLAlchemy URL (``postgresql://user@host:port/db``; the
``psycopg`` (3) driver is in the ``train`` extra), for workers on many machines.

Races guarded here:

- **Creating the study.** Only :func:`create` makes it (``load_if_exists=False``: a second
  ``create`` of the same name fails, also when two run at once: the storage refuses the
  duplicate name), and on an RDB it also makes the schema, before any worker connects (first
  connections that make it at once, as two ``create`` on an empty database, retry). The
  study's settings are one user attribute written in one operation; a worker
  (:func:`load`) refuses a study without it (not made by ``create``, or ``create`` not done).
- **The global trial budget.** Workers that each count N - 1 finished trials and then ask would
  together start more than N. :func:`ask_within_budget` counts first (to stop without asking)
  and then checks the number that the storage gave the new trial: numbers are dense and unique
  per study (the journal assigns them in log order under its lock; the RDB storage locks the
  study row while it numbers a trial), so trial numbers 0 .. N-1 are the budget, and a trial
  numbered N or more is told FAIL at once (user attribute ``over_budget``) and never runs. At
  most one such trial per worker is left in the study, visibly marked.

A worker that is killed (not interrupted) leaves its trial RUNNING, and it keeps its place in
the budget.
"""

from __future__ import annotations

import pathlib
import random
import time
import warnings
from typing import Any

import optuna
from optuna.storages.journal import JournalFileBackend
from optuna.trial import TrialState

__all__ = [
    "SPEC_ATTR",
    "SAMPLERS",
    "PRUNERS",
    "open_storage",
    "safe_url",
    "create",
    "load",
    "make_sampler",
    "make_pruner",
    "ask_within_budget",
]

#: the study user attribute that holds the sweep's settings (one JSON object)
SPEC_ATTR = "train.sweep"
SAMPLERS = ("tpe", "random")
PRUNERS = ("median", "threshold", "none")


def open_storage(text: str, *, new: bool = False) -> optuna.storages.BaseStorage:
    """The storage named by ``text``: an RDB for a URL (``scheme://...``), else a journal file
    (with ``new``, made with its folder if missing).

    Raises
    ------
    ValueError
        For a journal file that does not exist (unless ``new``), or a database that cannot be
        opened.
    """
    if "://" in text:
        return _rdb(text)
    path = pathlib.Path(text)
    if not new and not path.is_file():
        raise ValueError(f"no journal file {path}: run python -m train.sweep create first")
    path.parent.mkdir(parents=True, exist_ok=True)
    return optuna.storages.JournalStorage(JournalFileBackend(str(path)))


def _rdb(url: str, attempts: int = 5) -> optuna.storages.RDBStorage:
    """An RDB storage; the first connection to an empty database makes Optuna's schema, and
    when several processes do that at once all but one fail on a duplicate (PostgreSQL runs the
    schema's DDL in one transaction, which then rolls back): those retry, and find it made."""
    from sqlalchemy.exc import IntegrityError

    for attempt in range(attempts):
        try:
            return optuna.storages.RDBStorage(url, engine_kwargs={"pool_pre_ping": True})
        except IntegrityError as exc:
            if attempt == attempts - 1:
                raise ValueError(f"cannot open storage {safe_url(url)}: {exc}") from exc
            time.sleep(random.uniform(0.1, 0.5))
        except Exception as exc:  # SQLAlchemy: a bad URL, a missing driver, no server
            raise ValueError(f"cannot open storage {safe_url(url)}: {exc}") from exc
    raise AssertionError("unreachable")


def safe_url(url: str) -> str:
    """``url`` without its password (for messages); a journal path unchanged."""
    if "://" not in url:
        return url
    scheme, _, rest = url.partition("://")
    login, at, host = rest.rpartition("@")
    return f"{scheme}://{login.partition(':')[0]}{at}{host}" if at else url


def create(storage: optuna.storages.BaseStorage, name: str, spec: dict[str, Any]) -> None:
    """Create study ``name`` (minimising) holding ``spec``; ValueError if it exists."""
    try:
        study = optuna.create_study(
            storage=storage, study_name=name, direction="minimize", load_if_exists=False
        )
    except optuna.exceptions.DuplicatedStudyError as exc:
        raise ValueError(
            f"study {name!r} already exists in this storage (a study is created once; "
            "start workers with python -m train.sweep work, or choose another --study)"
        ) from exc
    study.set_user_attr(SPEC_ATTR, spec)


def load(
    storage: optuna.storages.BaseStorage,
    name: str,
    sampler: optuna.samplers.BaseSampler | None = None,
    pruner: optuna.pruners.BasePruner | None = None,
) -> tuple[optuna.Study, dict[str, Any]]:
    """Study ``name`` and its settings (``spec``) as :func:`create` wrote them.

    Raises
    ------
    ValueError
        If there is no such study, or it holds no sweep settings.
    """
    try:
        study = optuna.load_study(study_name=name, storage=storage, sampler=sampler, pruner=pruner)
    except KeyError as exc:
        raise ValueError(
            f"no study {name!r} in this storage: run python -m train.sweep create first"
        ) from exc
    spec = study.user_attrs.get(SPEC_ATTR)
    if not isinstance(spec, dict):
        raise ValueError(
            f"study {name!r} holds no train.sweep settings: it was not made by "
            "python -m train.sweep create, or that create has not finished"
        )
    return study, spec


def make_sampler(spec: dict[str, Any], seed: int) -> optuna.samplers.BaseSampler:
    """The study's sampler, seeded with the worker's ``seed``.

    ``tpe``: TPE, multivariate, with the constant liar (a running trial counts as a poor result,
    so that parallel workers do not sample the same point), after ``startup_trials`` random ones.
    """
    sampler = spec["sampler"]
    if sampler["name"] == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    with warnings.catch_warnings():  # multivariate and constant_liar are "experimental"
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.TPESampler(
            n_startup_trials=sampler["startup_trials"],
            multivariate=True,
            constant_liar=True,
            seed=seed,
        )


def make_pruner(spec: dict[str, Any]) -> optuna.pruners.BasePruner:
    """The study's pruner: ``median`` (a trial whose evaluation cost is above the median of the
    earlier trials' at the same timestep, after ``startup_trials`` trials and ``warmup_steps``
    timesteps), ``threshold`` (cost above ``threshold``) or ``none``."""
    pruner = spec["pruner"]
    if pruner["name"] == "median":
        return optuna.pruners.MedianPruner(
            n_startup_trials=pruner["startup_trials"], n_warmup_steps=pruner["warmup_steps"]
        )
    if pruner["name"] == "threshold":
        return optuna.pruners.ThresholdPruner(
            upper=pruner["threshold"], n_warmup_steps=pruner["warmup_steps"]
        )
    return optuna.pruners.NopPruner()


def ask_within_budget(study: optuna.Study, trials: int) -> optuna.Trial | None:
    """A new trial if the global budget of ``trials`` has room, else None (see the module)."""
    if len(study.get_trials(deepcopy=False)) >= trials:
        return None
    trial = study.ask()
    if trial.number >= trials:  # another worker asked between our count and our ask
        trial.set_user_attr("over_budget", True)
        study.tell(trial, state=TrialState.FAIL)
        return None
    return trial
