"""The sweep's storage on a real journal file: create once, the settings gate, the global budget
under concurrent asks (the RDB side is in test_train_sweep_postgres.py)."""

import threading

import optuna
import pytest
from optuna.trial import TrialState

from train import sweep_storage as st

SPEC = {
    "trials": 3,
    "sampler": {"name": "random", "startup_trials": 0},
    "pruner": {"name": "none", "startup_trials": 0, "warmup_steps": 0, "threshold": None},
}


def _at_once(n: int, work) -> list:
    """Run ``work(barrier)`` in ``n`` threads that start together; their results (an error in
    any thread is raised here)."""
    barrier, out, errors = threading.Barrier(n, timeout=60), [None] * n, []

    def run(i: int) -> None:
        try:
            out[i] = work(barrier)
        except BaseException as exc:  # noqa: B036 (re-raised in the main thread)
            errors.append(exc)
            barrier.abort()

    threads = [threading.Thread(target=run, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    if errors:
        raise errors[0]
    return out


def concurrent_asks(url_or_path: str, name: str, workers: int, budget: int) -> list:
    """``workers`` threads, each with its own storage handle, ask at once; their trial numbers
    (None: refused)."""

    def ask(barrier: threading.Barrier) -> int | None:
        study, _ = st.load(st.open_storage(url_or_path), name)
        barrier.wait()
        trial = st.ask_within_budget(study, budget)
        return None if trial is None else trial.number

    return _at_once(workers, ask)


def concurrent_creates(url_or_path: str, name: str, n: int) -> list[str]:
    """``n`` processes' worth of ``create`` at once (threads, each with its own storage handle
    opened at the same time: on an empty database each would make the schema); "ok" or
    "refused" for each."""

    def create(barrier: threading.Barrier) -> str:
        barrier.wait()
        storage = st.open_storage(url_or_path, new=True)
        try:
            st.create(storage, name, SPEC)
        except ValueError as exc:
            assert "already exists" in str(exc)
            return "refused"
        return "ok"

    return sorted(_at_once(n, create))


def check_budget(study: optuna.Study, numbers: list, budget: int) -> None:
    """Exactly ``budget`` trials were handed out, numbered 0 .. budget - 1; any other trial in
    the study is FAIL and marked over_budget."""
    assert sorted(n for n in numbers if n is not None) == list(range(budget))
    for trial in study.get_trials():
        if trial.number >= budget:
            assert trial.state == TrialState.FAIL and trial.user_attrs["over_budget"]
        else:
            assert trial.state == TrialState.RUNNING


def test_concurrent_workers_never_exceed_the_budget(tmp_path):
    path = str(tmp_path / "journal.log")
    st.create(st.open_storage(path, new=True), "race", SPEC)
    numbers = concurrent_asks(path, "race", workers=6, budget=3)
    study, _ = st.load(st.open_storage(path), "race")
    check_budget(study, numbers, 3)
    count = len(study.get_trials())
    assert st.ask_within_budget(study, 3) is None  # a late worker asks nothing more
    assert len(study.get_trials()) == count


def test_concurrent_creates_make_one_study(tmp_path):
    path = str(tmp_path / "journal.log")
    assert concurrent_creates(path, "once", 4) == ["ok", "refused", "refused", "refused"]
    assert [s.study_name for s in optuna.get_all_study_summaries(st.open_storage(path))] == ["once"]


def test_an_ask_after_a_stale_count_is_refused_and_marked(tmp_path, monkeypatch):
    """The interleaving the budget guards: a worker counted before another one asked."""
    path = str(tmp_path / "journal.log")
    st.create(st.open_storage(path, new=True), "stale", SPEC)
    first, _ = st.load(st.open_storage(path), "stale")
    late, _ = st.load(st.open_storage(path), "stale")
    assert st.ask_within_budget(first, 1).number == 0
    monkeypatch.setattr(late, "get_trials", lambda **kw: [])  # its count came before that ask
    assert st.ask_within_budget(late, 1) is None
    trials = first.get_trials()
    assert [t.state for t in trials] == [TrialState.RUNNING, TrialState.FAIL]
    assert trials[1].user_attrs == {"over_budget": True}


def test_a_study_is_created_once_and_workers_need_its_settings(tmp_path):
    path = str(tmp_path / "journal.log")
    with pytest.raises(ValueError, match="no journal file"):
        st.open_storage(path)
    st.open_storage(str(tmp_path / "new" / "journal.log"), new=True)  # makes its folder
    assert (tmp_path / "new" / "journal.log").is_file()
    storage = st.open_storage(path, new=True)
    st.create(storage, "once", SPEC)
    with pytest.raises(ValueError, match="already exists"):
        st.create(st.open_storage(path), "once", SPEC)
    with pytest.raises(ValueError, match="no study 'other'"):
        st.load(storage, "other")
    optuna.create_study(storage=storage, study_name="foreign")  # not made by train.sweep
    with pytest.raises(ValueError, match="holds no train.sweep settings"):
        st.load(storage, "foreign")
    assert st.load(storage, "once")[1] == SPEC


def test_samplers_and_pruners_of_the_settings():
    tpe = st.make_sampler({**SPEC, "sampler": {"name": "tpe", "startup_trials": 4}}, seed=7)
    assert isinstance(tpe, optuna.samplers.TPESampler)
    assert isinstance(st.make_sampler(SPEC, seed=7), optuna.samplers.RandomSampler)
    pruner = {"name": "median", "startup_trials": 2, "warmup_steps": 100, "threshold": None}
    assert isinstance(st.make_pruner({"pruner": pruner}), optuna.pruners.MedianPruner)
    pruner.update(name="threshold", threshold=1.0)
    assert isinstance(st.make_pruner({"pruner": pruner}), optuna.pruners.ThresholdPruner)
    assert isinstance(st.make_pruner(SPEC), optuna.pruners.NopPruner)


def test_urls_lose_their_password_in_messages():
    assert st.safe_url("postgresql://me:secret@db:5432/x") == "postgresql://me@db:5432/x"
    with pytest.raises(ValueError) as exc:
        st.open_storage("nosuchdialect://me:secret@db/x")
    assert "secret" not in str(exc.value)
