"""The committed comparison (``results/compare/scenarios.csv``) against independent expectations.

``test_compare.py`` checks that the benchmark runs and writes rows; this checks what the rows
say: identities of the scoring (passive's ratio is 1, LQR's score is 1, the suite row averages
the scenario rows), one cell recomputed here from rollouts with the env and the agent alone (no
``evaluate``, no ``scoring``), and the ordering the linear theory predicts on random roads.

The CSV is read by column name, and numbers are compared to a relative 1e-5: the file may be
written to ~6 significant digits (a rounding of 5e-7 relative), and a rollout on another
machine differs from the one that wrote it by ~1e-13 (FFT and libm ulps).
"""

import csv
import math
import pathlib

import numpy as np
import pytest

import agents
from macpherson_gym.evaluation import EVAL_SEED_BASE, SUITE
from macpherson_gym.roads import ISO8608
from tests.conftest import make

CSV = pathlib.Path(__file__).resolve().parents[2] / "results" / "compare" / "scenarios.csv"
REL = 1e-5  # ~6 significant digits
ENVS = ("macpherson_gym/QuarterCar-v0", "macpherson_gym/McPherson-v0")


def _rows() -> list[dict[str, str]]:
    with CSV.open(newline="") as f:
        return list(csv.DictReader(f))


def _num(row: dict[str, str], key: str) -> float:
    return float(row[key])


def _table(env_id: str) -> dict[tuple[str, str], dict[str, str]]:
    return {(r["controller"], r["scenario"]): r for r in _rows() if r["env"] == env_id}


def test_the_csv_covers_both_envs_and_the_whole_suite():
    rows = _rows()
    for env_id in ENVS:
        table = _table(env_id)
        for name in ("passive", "lqr", "lqr_preview"):
            scenarios = {sc for c, sc in table if c == name}
            assert scenarios == {s.name for s in SUITE} | {"suite"}, (env_id, name)
    assert {r["env"] for r in rows} == set(ENVS)


@pytest.mark.parametrize("env_id", ENVS)
def test_passive_ratio_is_one_and_lqr_score_is_one(env_id):
    table = _table(env_id)
    for (name, sc), row in table.items():
        if name == "passive":
            for key in row:
                if key.endswith("_ratio") and row[key] not in ("", "nan"):
                    assert _num(row, key) == pytest.approx(1.0, rel=REL), (sc, key)
            assert _num(row, "score") == pytest.approx(0.0, abs=REL), sc
        if name == "lqr":
            assert _num(row, "score") == pytest.approx(1.0, rel=REL), sc


@pytest.mark.parametrize("env_id", ENVS)
def test_suite_rows_are_the_mean_of_the_scenario_rows(env_id):
    table = _table(env_id)
    lqr_ratio = _num(table["lqr", "suite"], "cost_ratio")
    for name in {c for c, _ in table}:
        scen = [row for (c, sc), row in table.items() if c == name and sc != "suite"]
        suite = table[name, "suite"]
        mean_ratio = np.mean([_num(r, "cost_ratio") for r in scen])
        assert _num(suite, "cost_ratio") == pytest.approx(mean_ratio, rel=REL), name
        score = (1.0 - _num(suite, "cost_ratio")) / (1.0 - lqr_ratio)
        # the score's error: the ratios' rounding over 1 - (LQR's ratio ~0.6)
        assert _num(suite, "score") == pytest.approx(score, rel=REL, abs=10 * REL), name


@pytest.mark.parametrize("env_id", ENVS)
def test_preview_lqr_beats_lqr_beats_passive_on_every_iso_cell(env_id):
    """Linear theory: LQR is optimal without preview, preview adds information (never hurts)."""
    table = _table(env_id)
    iso = [s.name for s in SUITE if s.random]
    for sc in iso:
        costs = [_num(table[c, sc], "cost") for c in ("lqr_preview", "lqr", "passive")]
        assert costs[0] < costs[1] < costs[2], (sc, costs)


def test_a_pinned_cell_recomputed_from_rollouts():
    """LQR on the quarter car, ISO-C@20: cost = mean over the 5 road seeds of mean(-reward);
    tyre-load ratio = RMS of dynamic tyre load / static tyre load; seeds as the suite documents
    (``EVAL_SEED_BASE + 1000 * scenario index + j``)."""
    env_id, scenario = "macpherson_gym/QuarterCar-v0", "ISO-C@20"
    index = [s.name for s in SUITE].index(scenario)
    row = _table(env_id)["lqr", scenario]
    n_seeds = int(_num(row, "n_seeds"))
    assert n_seeds == 5
    env = make(env_id, road=ISO8608("C"), speed=20.0, duration_s=10.0)
    agent = agents.make("lqr", env)
    p = env.unwrapped.params
    static = (p.ms + p.mu) * 9.81
    costs, loads = [], []
    for j in range(n_seeds):
        obs, _ = env.reset(seed=EVAL_SEED_BASE + 1000 * index + j)
        rewards, dyn = [], []
        while True:
            obs, reward, term, trunc, info = env.step(agent.predict(obs)[0])
            rewards.append(reward)
            dyn.append(info["dynamic_tyre_load_n"])
            if term or trunc:
                break
        assert not term and len(rewards) == 1000
        costs.append(-np.mean(rewards))
        loads.append(math.sqrt(np.mean((np.asarray(dyn) / static) ** 2)))
    assert _num(row, "cost") == pytest.approx(np.mean(costs), rel=REL)
    assert _num(row, "tyre_load_ratio_rms") == pytest.approx(np.mean(loads), rel=REL)
