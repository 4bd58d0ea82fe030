"""Where comparison runs write, the precision of what they write, and that the process pool
computes exactly what the serial run computes."""

import csv
import functools
import pathlib
import re

import numpy as np
import pytest

from benchmarks import compare
from benchmarks.compare_jobs import Controller
from benchmarks.compare_plots import pareto_figure
from benchmarks.compare_report import CSV_DIGITS, write_csv
from benchmarks.progress import Progress

QC = "macpherson_gym/QuarterCar-v0"


def test_only_the_full_default_run_writes_results():
    assert compare.parse_args([]).out == compare.OUT
    full = compare.parse_args(["--workers", "1", "--seeds", "5", "--out", "/tmp/x"])
    assert full.partial == [] and full.out == pathlib.Path("/tmp/x")
    assert compare.parse_args(["--quick"]).out == compare.QUICK_OUT
    for argv in (["--seeds", "3"], ["--envs", QC], ["--no-optimise"], ["--opt-evals", "10"],
                 ["--opt-episodes", "2"], ["--frontier-seeds", "0"]):  # fmt: skip
        args = compare.parse_args(argv)
        assert args.out == compare.PARTIAL_OUT and args.partial, argv
    assert not str(compare.QUICK_OUT).startswith("results")
    assert "runs/" in (compare.REPO / ".gitignore").read_text().split()


@pytest.mark.parametrize("out", ["results/compare", "results", "results/other/x",
                                 str(compare.REPO / "results" / "compare")])  # fmt: skip
@pytest.mark.parametrize("partial", [["--quick"], ["--envs", QC], ["--seeds", "2"]])
def test_a_partial_run_into_results_is_refused(out, partial, capsys):
    with pytest.raises(SystemExit) as exc:
        compare.parse_args([*partial, "--out", out])
    assert exc.value.code == 2
    assert "error: --out" in capsys.readouterr().err


def test_quick_defaults_yield_to_explicit_options():
    args = compare.parse_args(["--quick", "--seeds", "1", "--opt-evals", "4"])
    assert (args.seeds, args.opt_evals, args.opt_episodes, args.frontier_seeds) == (1, 4, 2, 1)
    assert compare.parse_args(["--quick"]).seeds == 2


def test_csv_numbers_have_the_stated_significant_digits(tmp_path):
    rows = [{"env": "e", "controller": "c", "scenario": "s", "n_seeds": 5, "cost": 1 / 3,
             "cost_ci": 2.0 / 3e-7, "score": float("nan")},
            {"env": "e", "controller": "d", "scenario": "suite", "cost": 1.0}]  # fmt: skip
    write_csv(tmp_path / "x.csv", rows)
    with (tmp_path / "x.csv").open(newline="") as f:
        read = list(csv.DictReader(f))
    assert list(read[0]) == ["controller", "env", "scenario", "cost", "cost_ci", "n_seeds",
                             "score"]  # fmt: skip
    assert read[0]["cost"] == "0.333333" and read[0]["cost_ci"] == "6.66667e+06"
    assert (read[0]["n_seeds"], read[0]["score"]) == ("5", "nan")
    assert (read[1]["cost"], read[1]["n_seeds"]) == ("1", "")  # a missing key: empty
    assert CSV_DIGITS == 6


def test_figures_are_byte_stable_and_carry_no_version(tmp_path):
    rows = [{"controller": n, "scenario": "ISO-A@10", f"{k}_ratio": v}
            for n, v in (("passive", 1.0), ("lqr", 0.8))
            for k in ("acc_wk_rms", "tyre_load_ratio_rms", "travel_rms_m")]  # fmt: skip
    front = {QC: [{"factor": 1.0, "acc_wk_rms": 0.9, "tyre_load_ratio_rms": 1.0}]}
    for name in ("a.png", "b.png"):
        pareto_figure({QC: rows}, front, tmp_path / name)
    data = (tmp_path / "a.png").read_bytes()
    assert data == (tmp_path / "b.png").read_bytes()
    assert b"Software" not in data and b"Matplotlib" not in data


def test_progress_prints_a_line_per_10_percent_mark_in_logs(capsys):
    with Progress(100, "x") as bar:
        bar.update("a", n=25)  # passes 10 and 20: one line
        for _ in range(4):
            bar.update("b")  # 26 ... 29: none
        bar.update("c", n=71)  # to the end
    lines = capsys.readouterr().err.splitlines()
    assert [re.search(r"\d+/100", line).group() for line in lines] == ["25/100", "100/100"]


def _small_controllers(env_id, log):
    """Passive, preview LQR (env options) and the frontier's LQR design: a small run."""
    make = compare.make_agent
    return [Controller("passive", functools.partial(make, "passive")),
            Controller("lqr", functools.partial(make, "lqr")),
            Controller("lqr_preview_comfort", functools.partial(make, "lqr_preview", comfort=True),
                       {"preview": compare.PREVIEW_STEPS})]  # fmt: skip


def _bits(value):
    """``value`` with every float and array replaced by its bytes (NaN compares equal)."""
    if isinstance(value, dict):
        return [(k, _bits(v)) for k, v in value.items()]  # key order too
    if isinstance(value, (list, tuple)):
        return [_bits(v) for v in value]
    if isinstance(value, (float, np.ndarray, np.generic)):
        a = np.asarray(value)
        return (a.dtype.str, a.shape, a.tobytes())
    return value


def test_the_process_pool_computes_what_the_serial_run_computes(monkeypatch):
    """Every record, bump history and frontier point bit for bit, with the optimised passive
    car (a job that makes another) in both."""
    monkeypatch.setattr(compare, "controllers", _small_controllers)
    monkeypatch.setattr(compare, "FRONTIER_FACTORS", (0.1, 1.0))
    argv = ["--quick", "--envs", QC, "--seeds", "2", "--opt-evals", "2", "--opt-episodes", "1"]
    out = {}
    for workers in (1, 2):
        args = compare.parse_args([*argv, "--workers", str(workers)])
        results = compare.run(args)
        out[workers] = _bits((results, args.histories, args.frontier))
        assert list(results[QC]) == ["passive", "passive_opt", "lqr", "lqr_preview_comfort"]
        assert len(args.frontier[QC]) == len(compare.FRONTIER_FACTORS)
        hist = args.histories[QC]["lqr"]
        assert np.all(np.isfinite(hist["body_acc_mps2"])) and len(hist["time_s"]) == 300
    assert out[1] == out[2]
