"""The suite v1 comparison: where runs write, the CSV's rounding, a small run end to end."""

import pytest

from benchmarks import compare, compare_v1
from benchmarks.compare_v1_report import _pair
from macpherson_gym.tracks import TRACKS


def test_only_full_track_runs_write_results():
    args = compare_v1.parse_args([])
    assert args.out == compare_v1.OUT and args.tracks == list(TRACKS) and not args.partial
    args = compare_v1.parse_args(["--track", "ride", "--workers", "1"])
    assert args.out == compare_v1.OUT and args.tracks == ["ride"]
    assert compare_v1.parse_args(["--quick"]).out == compare_v1.QUICK_OUT
    for argv in (["--seeds", "2"], ["--envs", "McPherson"], ["--frontier-seeds", "0"]):
        assert compare_v1.parse_args(argv).out == compare_v1.PARTIAL_OUT, argv
    with pytest.raises(SystemExit):
        compare_v1.parse_args(["--quick", "--out", "results/x"])
    assert compare.parse_args([]).out == compare.OUT  # the v0 parser (--suite v0) is unchanged


def test_half_widths_are_rounded_to_their_means_last_digit():
    assert _pair(1.23456789, 0.000123456) == ("1.23457", "0.00012")
    assert _pair(1234.56789, 12.3456) == ("1234.57", "12.35")
    assert _pair(0.0123456789, 0.0000004) == ("0.0123457", "0.0000004")
    assert _pair(2.5e7, 1234.5) == ("2.5e+07", "1200")  # a step of 100
    assert _pair(0.0, 0.0) == ("0", "0.00000")
    assert _pair(float("nan"), None) == ("nan", "")


def _quick_summary(tmp_path, track: str) -> str:
    """A quick run of ``track`` on the quarter car (one seed) into ``tmp_path``: its summary."""
    compare.main(["--quick", "--track", track, "--envs", "QuarterCar", "--seeds", "1",
                  "--workers", "1", "--out", str(tmp_path)])  # fmt: skip
    return (tmp_path / track / "summary.md").read_text()


def test_a_quick_track_run_writes_its_tables(tmp_path, capsys):
    summary = _quick_summary(tmp_path, "ride")
    for text in ("| passive | 0.000 |", "| lqr | 1.000 |", "ISO 8608 roads", "Events drawn",
                 "Bound on the ISO cells", "contact loss [% time]", "(v0 policy)"):  # fmt: skip
        assert text in summary, text
    assert (tmp_path / "ride" / "pareto.png").stat().st_size > 10_000
    csv = (tmp_path / "ride" / "scenarios.csv").read_text()
    assert "bound,ISO-C@20" in csv and ",lqr,all," in csv


def test_the_sensors_track_runs_lqg_and_full_state_lqr_on_the_same_roads(tmp_path):
    summary = _quick_summary(tmp_path, "sensors")
    for text in ("| passive | 0.000 |", "| lqg | 1.000 |", "| lqr (full state) |",
                 "H2 value of full-state LQR"):  # fmt: skip
        assert text in summary, text


def test_a_quick_harsh_run_reports_what_binds_and_the_clairvoyant(tmp_path):
    summary = _quick_summary(tmp_path, "harsh")
    for text in ("| mpc | 1.000 |", "| clairvoyant (best found) |", "What binds",
                 "event steps at the force limit", "Cost / passive per scenario",
                 "Against LQR, seed-paired", "The room left for learning",
                 "Bound on the ISO cells: none"):  # fmt: skip
        assert text in summary, text
    assert "bound," not in (tmp_path / "harsh" / "scenarios.csv").read_text()


def test_a_quick_semi_active_run_reports_the_room_left_to_the_clairvoyant(tmp_path):
    summary = _quick_summary(tmp_path, "semi_active")
    for text in ("| lqr_clipped | 1.000 |", "| semi_mpc |", "| skyhook_on_off |",
                 "| clairvoyant (best found) |", "Cost / passive per scenario",
                 "The room left for learning: lqr_clipped - clairvoyant (best found)",
                 "Bound on the ISO cells: none"):  # fmt: skip
        assert text in summary, text
