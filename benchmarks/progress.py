"""A dependency-free progress bar on stderr."""

from __future__ import annotations

import sys
import time


class Progress:
    """``with Progress(total, "label") as bar: bar.update(note)``."""

    def __init__(self, total: int, label: str = "", width: int = 30) -> None:
        self.total, self.label, self.width = max(1, total), label, width
        self.done, self.start = 0, time.perf_counter()

    def update(self, note: str = "", n: int = 1) -> None:
        """Count ``n`` more units done; ``note`` says what was done last."""
        before, self.done = self.done, self.done + n
        frac = min(1.0, self.done / self.total)
        tty = sys.stderr.isatty()
        step = max(1, self.total // 10)
        if not tty and self.done // step == before // step and self.done < self.total:
            return  # in logs: a line each time a 10 % mark is passed, and at the end
        elapsed = time.perf_counter() - self.start
        eta = elapsed / frac - elapsed if frac > 0 else 0.0
        bar = "#" * int(frac * self.width)
        sys.stderr.write(
            ("\r" if tty else "") + f"{self.label} [{bar:<{self.width}}] {self.done}/{self.total} "
            f"{elapsed:5.0f}s (eta {eta:4.0f}s) {note[:40]:<40}" + ("" if tty else "\n")
        )
        sys.stderr.flush()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        if sys.stderr.isatty():
            sys.stderr.write("\n")
        sys.stderr.flush()
