"""``waterrunner._json``: the one converter to JSON-safe values (CLI output, manifests,
baselines)."""

from __future__ import annotations

import doctest
import json
import math
from pathlib import Path
from types import MappingProxyType

import numpy as np

from waterrunner import _json


def test_docstring_examples():
    result = doctest.testmod(_json)
    assert result.attempted > 0 and result.failed == 0


def test_everything_the_callers_hand_it_becomes_strict_json():
    value = {
        "path": Path("out") / "report.md",
        "array": np.array([[1.0, np.nan], [np.inf, 2.0]]),
        "scalars": (np.int64(3), np.float32(0.5), np.bool_(True), -math.inf),
        "mapping": MappingProxyType({1: "one"}),
        "none": None,
    }
    safe = _json.jsonable(value)
    assert safe == {
        "path": str(Path("out") / "report.md"),
        "array": [[1.0, None], [None, 2.0]],
        "scalars": [3, 0.5, True, None],
        "mapping": {"1": "one"},
        "none": None,
    }
    assert type(safe["scalars"][0]) is int and type(safe["scalars"][2]) is bool
    json.dumps(safe, allow_nan=False)
    assert _json.finite_or_none(np.float64(np.nan)) is None and _json.finite_or_none(2) == 2.0
