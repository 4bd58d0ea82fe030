"""How many digits the validation's CSV files hold, and why (rows rounded before writing).

The dynamic runs are fixed-step RK4 (no adaptive tolerance): ours at 2 ms, MuJoCo at 0.5 ms.
Their accuracy sets the digits worth storing:

* ours: repeating a run with 2 and 4 RK4 substeps per 2 ms sample moves peaks by at most
  6e-7, settling times by 1e-7 and the acceleration history by 1.1e-6 RMS (relative; pothole
  5 cm @ 10 m/s the worst case), the RK4 truncation error of the stored run;
* MuJoCo: halving its time step (and with it solref) moves its peaks by up to 5e-5
  (``solver_settings.csv``): its constraint softness, larger still.

So a stored value is good to about 1e-6 of its size at best: :data:`DIGITS` = 6 significant
digits. A *difference* of two such values (MuJoCo against ours: peak and settling-time
differences, RMS of the difference of the histories, largest load difference) is then known to
the last stored digit of its operands, not to 6 digits of its own: it is rounded to that
absolute step (``1e-6`` of the operands' size, i.e. :data:`DIFF_PCT_DECIMALS` decimals of a
per cent). Written with 10 significant digits, those small differences of nearly equal numbers
showed the floating-point path: MuJoCo 4.0.x and 4.1.0 (and the build the first results were
made with) differ by about 1e-11 relative in the trajectories, 1e-8 to 1e-5 relative in the
differences. At the steps here that noise is 4 to 5 orders of magnitude below half a step.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

__all__ = ["DIGITS", "DIFF_PCT_DECIMALS", "significant", "to_step", "step_of", "rounded_rows"]

DIGITS = 6  # significant digits a stored value of the dynamic runs supports (see above)
DIFF_PCT_DECIMALS = DIGITS - 2  # a difference in % of the operands: 1e-6 of them = 1e-4 %


def significant(value: float, digits: int = DIGITS) -> float:
    """``value`` rounded to ``digits`` significant digits (0 and non-finite unchanged)."""
    if value == 0.0 or not math.isfinite(value):
        return value
    return round(value, digits - 1 - math.floor(math.log10(abs(value)))) + 0.0


def step_of(scale: float, digits: int = DIGITS) -> int:
    """Decimals of the last of ``digits`` significant digits of a value of size ``scale``."""
    return digits - 1 - math.floor(math.log10(abs(scale))) if scale else digits


def to_step(value: float, decimals: int) -> float:
    """``value`` rounded to ``decimals`` decimals; a rounded -0 is written as 0."""
    return value if not math.isfinite(value) else round(value, decimals) + 0.0


def rounded_rows(
    rows: Iterable[dict[str, Any]],
    diff_pct: Sequence[str] = (),
    absolute: dict[str, float | Callable[[dict[str, Any]], float]] | None = None,
) -> list[dict[str, Any]]:
    """Copies of ``rows`` for a CSV: every float to :data:`DIGITS` significant digits.

    ``diff_pct`` keys (differences in % of the operands) go to :data:`DIFF_PCT_DECIMALS`
    decimals; ``absolute`` maps a key to the size of its operands (a number, or a function of
    the row), and that key goes to the last stored digit of a value of that size.
    """
    out = []
    for row in rows:
        new = {}
        for key, value in row.items():
            if not isinstance(value, float):  # numpy float64 is a float; str, int, bool kept
                new[key] = value
            elif key in diff_pct:
                new[key] = to_step(value, DIFF_PCT_DECIMALS)
            elif absolute and key in absolute:
                scale = absolute[key]
                new[key] = to_step(value, step_of(scale(row) if callable(scale) else scale))
            else:
                new[key] = significant(value)
        out.append(new)
    return out
