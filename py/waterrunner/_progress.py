"""Progress of long jobs on stderr: the one helper every long job of the package and its
commands report through.

A long job takes ``progress``: ``True`` for a bar on stderr, a callable
``progress(done, total, label)`` (called as work completes, last with ``done == total``; most
jobs also call it with ``done = 0`` when they start), or ``None``/``False`` for silence.
:func:`progress_fn` turns the argument into a callable or None; :func:`track` reports a loop.

On a terminal the bar is tqdm's (rewritten in place: count, elapsed time, ETA, rate, the
label). Elsewhere (a log file, a pipe, a test) it writes no control characters: one plain line
when the job starts, at most one every :data:`LOG_INTERVAL_S` seconds, and one when it ends::

    stability map: 67/175 cells, 1 min 01 s elapsed, ETA 1 min 38 s  5 EI × 5 K_d × 7 f

tqdm is imported only when a bar is drawn on a terminal.
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

from waterrunner.errors import InvalidParameterError

__all__ = ["LOG_INTERVAL_S", "Bar", "ProgressFn", "duration", "progress_fn", "track"]

T = TypeVar("T")

ProgressFn = Callable[[int, int, str], None]
"""``progress(done, total, label)``: ``done`` of ``total`` units finished; ``label`` says what
is running or what just finished."""

#: Off a terminal, at most one line every this many seconds (besides the first and the last).
LOG_INTERVAL_S = 30.0


def duration(seconds: float) -> str:
    """``"42 s"``, ``"3 min 05 s"``, ``"1 h 02 min"``; ``"?"`` when not finite."""
    if not math.isfinite(seconds):
        return "?"
    s = max(0, round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


def _is_terminal(stream: Any) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or a closed stream
        return False


class Bar:
    """A :data:`ProgressFn` writing to stderr: tqdm's bar on a terminal, plain lines elsewhere
    (see the module docs). ``title`` names the job, ``unit`` what it counts."""

    def __init__(self, title: str, unit: str = "runs", *, interval: float = LOG_INTERVAL_S):
        self.title = title
        self.unit = unit
        self.interval = float(interval)
        self._stream = sys.stderr
        self._tqdm: Any = None
        self._t0: float | None = None
        self._last_line = -math.inf
        self._closed = False

    def __call__(self, done: int, total: int, label: str = "") -> None:
        if self._closed:
            return
        now = time.perf_counter()
        if self._t0 is None:
            self._t0 = now
            if _is_terminal(self._stream):
                from tqdm import tqdm

                self._tqdm = tqdm(
                    total=total, desc=self.title, unit=self.unit, file=self._stream, leave=True
                )
        finished = done >= total
        if self._tqdm is not None:
            self._tqdm.total = total
            self._tqdm.set_postfix_str(label, refresh=False)
            self._tqdm.update(done - self._tqdm.n)
            if finished:
                self._tqdm.close()
        elif finished or now - self._last_line >= self.interval:
            self._last_line = now
            self._stream.write(self.line(done, total, now - self._t0, label) + "\n")
            self._stream.flush()
        self._closed = finished

    def line(self, done: int, total: int, elapsed: float, label: str) -> str:
        """The plain line: count, elapsed time, ETA (``done in`` when finished), label."""
        head = f"{self.title}: {done}/{total} {self.unit}"
        if done >= total:
            text = f"{head}, done in {duration(elapsed)}"
        else:
            eta = elapsed / done * (total - done) if done > 0 else math.inf
            text = f"{head}, {duration(elapsed)} elapsed, ETA {duration(eta)}"
        return f"{text}  {label}" if label else text


def progress_fn(
    progress: bool | ProgressFn | None, title: str, unit: str = "runs"
) -> ProgressFn | None:
    """``True`` → a :class:`Bar` titled ``title`` counting ``unit``; a callable → itself;
    ``None``/``False`` → None; anything else is an
    :class:`~waterrunner.errors.InvalidParameterError` naming ``progress``."""
    if progress is None or progress is False:
        return None
    if progress is True:
        return Bar(title, unit)
    if callable(progress):
        return progress
    raise InvalidParameterError(
        f"progress must be None, a bool or a callable(done, total, label), got {progress!r}",
        "progress",
    )


def track(
    items: Sequence[T],
    progress: bool | ProgressFn | None,
    title: str,
    unit: str = "runs",
    label: Callable[[T], str] = str,
) -> Iterator[T]:
    """``items`` one by one, reporting through :func:`progress_fn` ``(progress, title, unit)``
    before each (labelled ``label(item)``: what runs now) and once after the last."""
    report = progress_fn(progress, title, unit)
    n = len(items)
    for i, item in enumerate(items):
        if report is not None:
            report(i, n, label(item))
        yield item
    if report is not None:
        report(n, n, "")
