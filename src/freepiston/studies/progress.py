"""A small progress counter with ETA on stderr (no dependency)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


def _clock(seconds: float) -> str:
    seconds = max(0.0, seconds)
    if seconds < 60:
        return f"{seconds:.0f} s"
    minutes, sec = divmod(int(seconds + 0.5), 60)
    if minutes < 60:
        return f"{minutes}:{sec:02d}"
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{sec:02d}"


class StatusLine:
    """One status line on a stream: redrawn in place (``\\r``) on a terminal; on a file or
    pipe, one full line per update at most every ``every`` seconds (and the last one)."""

    def __init__(self, stream: TextIO | None = None, every: float = 5.0):
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.every = 0.2 if self.tty else every
        self._last = -1e9
        self._open = False  # a redrawn line not yet ended

    def show(self, text: str, final: bool = False) -> None:
        """Write ``text`` if the throttle allows (always when ``final``)."""
        now = time.perf_counter()
        if not final and now - self._last < self.every:
            return
        self._last = now
        if self.tty:
            self.stream.write("\r" + text + ("\n" if final else ""))
            self._open = not final
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        """End a line left open on a terminal."""
        if self._open:
            self.stream.write("\n")
            self.stream.flush()
            self._open = False


class Progress:
    """``label: 12/50 [#####.....] 24% elapsed 3 s, ETA 10 s``.

    ``done`` points were already on file (a resumed sweep); the ETA uses only the
    points computed in this run. On a terminal the line is redrawn in place; on a
    file or pipe one line is written every ``every`` seconds and at the end
    (:class:`StatusLine`).
    """

    def __init__(self, total: int, done: int = 0, label: str = "sweep",
                 stream: TextIO | None = None, every: float = 5.0, enabled: bool = True):
        self.total, self.start_done, self.done, self.label = total, done, done, label
        self.status = StatusLine(stream, every)
        self.enabled = enabled
        self.t0 = time.perf_counter()
        if done and enabled:
            self.status.stream.write(f"{label}: {done}/{total} points already on file\n")

    def line(self) -> str:
        elapsed = time.perf_counter() - self.t0
        new = self.done - self.start_done
        left = self.total - self.done
        eta = f", ETA {_clock(elapsed / new * left)}" if new and left else ""
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(20 * frac) + "." * (20 - int(20 * frac))
        return (f"{self.label}: {self.done}/{self.total} [{bar}] {100 * frac:3.0f}% "
                f"elapsed {_clock(elapsed)}{eta}")

    def advance(self, n: int = 1) -> None:
        self.done += n
        if self.enabled:
            self.status.show(self.line(), final=self.done >= self.total)

    def close(self) -> None:
        if self.enabled:
            self.status.close()
