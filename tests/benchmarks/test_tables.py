"""The one CSV writer of the benchmarks, in its default (validation, sweep) format."""

import numpy as np

from benchmarks.tables import save_csv


def test_default_csv_format(tmp_path):
    rows = [{"case": "bump", "x": 1 / 3, "n": 12345678901, "ok": True},
            {"case": "step", "y": np.float32(0.25), "x": float("nan"), "n": None}]  # fmt: skip
    save_csv(tmp_path / "sub" / "t.csv", rows, digits=4)
    text = (tmp_path / "sub" / "t.csv").read_bytes().decode()
    assert text == "case,x,n,ok,y\r\nbump,0.3333,12345678901,True,-\r\nstep,n/a,-,-,0.25\r\n"
