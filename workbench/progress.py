"""A minimal progress bar on stderr, shown only on a terminal."""
from __future__ import annotations

import sys
import time


class Progress:
    """``with Progress(total, label, enabled=None) as bar: bar.update(n)``.

    ``enabled=None`` shows the bar only when stderr is a TTY, so logs and CI stay quiet.
    """

    def __init__(self, total: int, label: str = "", enabled=None, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = (hasattr(self.stream, "isatty") and self.stream.isatty()) if enabled is None else enabled
        self.total, self.label, self.done = max(int(total), 1), label, 0
        self._t0 = time.perf_counter()

    def __enter__(self):
        return self

    def update(self, n: int = 1):
        self.done += n
        if self.enabled:
            frac = min(self.done / self.total, 1.0)
            bar = "#" * int(30 * frac)
            el = time.perf_counter() - self._t0
            self.stream.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}% {el:6.1f} s")
            self.stream.flush()

    def __exit__(self, *exc):
        if self.enabled:
            self.stream.write("\n")
            self.stream.flush()
        return False
