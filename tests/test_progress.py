"""The progress bar every long job reports through (``waterrunner._progress``): tqdm on a
terminal, plain lines with elapsed time and ETA elsewhere."""

from __future__ import annotations

import io
import sys

import pytest

from waterrunner import _progress
from waterrunner._progress import Bar, duration, progress_fn, track
from waterrunner.errors import InvalidParameterError


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_durations_read_as_seconds_minutes_hours():
    assert duration(0.4) == "0 s" and duration(42.4) == "42 s"
    assert duration(185) == "3 min 05 s" and duration(3720) == "1 h 02 min"
    assert duration(float("inf")) == "?"


def test_off_a_terminal_one_plain_line_at_start_now_and_then_and_at_the_end(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    clock = iter([0.0, 10.0, 40.0, 45.0, 100.0])
    monkeypatch.setattr(_progress.time, "perf_counter", lambda: next(clock))
    bar = Bar("map", "cells")  # lines at most every 30 s
    for done in range(4):
        bar(done, 4, f"cell {done}")
    bar(4, 4, "")
    assert err.getvalue().splitlines() == [
        "map: 0/4 cells, 0 s elapsed, ETA ?  cell 0",
        "map: 2/4 cells, 40 s elapsed, ETA 40 s  cell 2",  # 1/4 at 10 s: too soon
        "map: 4/4 cells, done in 1 min 40 s",
    ]
    bar(4, 4, "again")  # finished: silent
    assert err.getvalue().count("\n") == 3
    assert "\r" not in err.getvalue() and "\x1b" not in err.getvalue()


def test_on_a_terminal_tqdm_rewrites_one_line(monkeypatch):
    err = _Terminal()
    monkeypatch.setattr(sys, "stderr", err)
    bar = Bar("Fig. 9 sweep", "runs")
    for done in range(4):  # 0 … 3 of 3
        bar(done, 3, "f = 1 Hz")
    text = err.getvalue()
    assert "\r" in text and "Fig. 9 sweep" in text and "3/3" in text and "f = 1 Hz" in text
    assert "<00:00" in text  # tqdm's elapsed<remaining


def test_progress_fn_and_track(monkeypatch):
    assert progress_fn(None, "x") is None and progress_fn(False, "x") is None
    assert isinstance(progress_fn(True, "x"), Bar)
    calls = []

    def fn(*a):
        calls.append(a)

    assert progress_fn(fn, "x") is fn
    with pytest.raises(InvalidParameterError, match="progress") as caught:
        progress_fn("yes", "x")  # type: ignore[arg-type]
    assert caught.value.name == "progress"
    assert list(track(["ground", "water"], fn, "gait stability", "surfaces")) == ["ground", "water"]
    assert calls == [(0, 2, "ground"), (1, 2, "water"), (2, 2, "")]
    assert list(track([1, 2], None, "quiet")) == [1, 2]
