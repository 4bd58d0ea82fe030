"""Markdown and CSV tables for the validation and sweep benchmarks."""

from __future__ import annotations

import csv
import pathlib
from collections.abc import Sequence
from typing import Any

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


def save_csv(path: pathlib.Path, rows: Sequence[dict[str, Any]], digits: int = 10) -> None:
    """Write ``rows`` (dicts; the union of their keys, in first-seen order) as CSV.

    Numbers are written with ``digits`` significant digits.
    """
    names: dict[str, None] = {}
    for row in rows:
        names.update(dict.fromkeys(row))
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(names)
        writer.writerows([[_cell(row.get(n), f".{digits}g") for n in names] for row in rows])
