"""Markdown and CSV tables of the benchmarks (validation, sweeps and the comparison)."""

from __future__ import annotations

import csv
import pathlib
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = ["Column", "markdown", "save_csv"]

Column = tuple[str, str, str]  # (header, row key, format spec such as ".3f"; "" for str())


def _cell(value: Any, spec: str) -> str:
    if value is None:
        return "-"
    if spec and isinstance(value, (int, float)) and not isinstance(value, bool):
        return "n/a" if value != value else format(value, spec)  # NaN: not settled
    return str(value)


def markdown(rows: Sequence[dict[str, Any]], columns: Sequence[Column]) -> str:
    """A Markdown table of ``rows`` with the given columns."""
    head = "| " + " | ".join(h for h, _, _ in columns) + " |"
    rule = "|" + "---|" * len(columns)
    body = ["| " + " | ".join(_cell(r.get(k), f) for _, k, f in columns) + " |" for r in rows]
    return "\n".join([head, rule, *body])


def save_csv(
    path: pathlib.Path,
    rows: Sequence[dict[str, Any]],
    digits: int = 10,
    *,
    columns: Sequence[str] | None = None,
    missing: str = "-",
    nan: str = "n/a",
) -> None:
    """Write ``rows`` (dicts) as CSV, one column per key.

    Parameters
    ----------
    path : pathlib.Path
        The file (its directory is made if needed).
    rows : sequence of dict
        One dict per row.
    digits : int
        Significant digits of every float (integers are written exactly).
    columns : sequence of str, optional
        Column order; default the union of the rows' keys in first-seen order.
    missing, nan : str
        The cell of a key a row lacks (or holds as None), and of a NaN.
    """
    if columns is None:
        columns = list({k: None for row in rows for k in row})

    def cell(value: Any) -> str:
        if value is None:
            return missing
        if isinstance(value, (float, np.floating)):
            return nan if value != value else format(float(value), f".{digits}g")
        return str(value)

    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows([[cell(row.get(k)) for k in columns] for row in rows])
