"""train.sweep on many machines: a real PostgreSQL server (a throwaway cluster on a loopback
port, :mod:`tests.train._postgres`), two workers on its URL, and concurrent asks against the
global budget. Skipped only outside CI where PostgreSQL is not installed (``.ci/run`` installs
it)."""

import os

import pytest

from tests.train import _postgres
from tests.train import _sweep_tiny as tiny
from tests.train.test_train_sweep_storage import (
    check_budget,
    concurrent_asks,
    concurrent_creates,
)
from train import sweep_storage as st


@pytest.fixture(scope="module")
def postgres_url():
    if _postgres.bin_dir() is None:
        if os.environ.get("CI"):
            pytest.fail("PostgreSQL is not installed (.ci/run installs it)")
        pytest.skip("PostgreSQL is not installed")
    with _postgres.cluster() as url:
        yield url


@pytest.mark.slow
def test_two_workers_share_a_database(tmp_path, capsys, postgres_url):
    runs = tmp_path / "runs"
    tiny.create(tmp_path, postgres_url, 2)
    outs = tiny.workers(postgres_url, runs, 2)
    study, _ = st.load(st.open_storage(postgres_url), "tiny")
    tiny.check_sweep(study, runs, outs, 2)
    tiny.check_best(capsys, postgres_url, study)


def test_concurrent_creates_and_asks_on_the_database(postgres_url):
    assert concurrent_creates(postgres_url, "race", 4) == ["ok", "refused", "refused", "refused"]
    numbers = concurrent_asks(postgres_url, "race", workers=6, budget=3)
    check_budget(st.load(st.open_storage(postgres_url), "race")[0], numbers, 3)
