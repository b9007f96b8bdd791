"""``--json``: stdout is the JSON document alone, whatever else the command's computation
writes to stdout (Python's ``print``, a raw write to file descriptor 1, a child process):
that goes to stderr (waterrunner.cli._args.json_output). Run in a subprocess, as the
``waterrunner`` command runs, and in-process through ``waterrunner.cli.main``.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from waterrunner import _core
from waterrunner.cli import main
from waterrunner.cli._args import json_output, print_json

#: Patches ``MODULE:NAME`` (its first argument) to write to stdout four ways before it
#: computes, then runs the command line of its other arguments.
NOISY = """
import importlib, os, subprocess, sys
import waterrunner.cli

module, name = sys.argv[1].split(":")
module = importlib.import_module(module)
real = getattr(module, name)

def noisy(*args, **kwargs):
    print("noise: print")
    os.write(1, b"noise: fd 1\\n")
    subprocess.run([sys.executable, "-c", "print('noise: a child')"], check=True)
    print("noise: sys.__stdout__", file=sys.__stdout__)
    return real(*args, **kwargs)

setattr(module, name, noisy)
sys.exit(waterrunner.cli.main(sys.argv[2:]))
"""
NOISE = ("noise: print", "noise: fd 1", "noise: a child", "noise: sys.__stdout__")

STABILITY_MAP = ["stability-map", "--ei", "1.22e-3", "--kd", "0.003", "--freq", "6,7"]
STABILITY_MAP += ["--periods", "4", "--param", "joint_contact=0", "--quiet"]
BASELINES = ["baselines", "--terrain", "water", "--episodes", "1", "--gaits", "trot,pronk"]
BASELINES += ["--freqs", "9", "--max-steps", "4", "--quiet"]


@pytest.mark.parametrize(
    ("name", "argv", "key"),
    [
        ("waterrunner._core:stability_map", [*STABILITY_MAP, "--json"], "cells"),
        ("waterrunner.baselines:evaluate", ["--json", *BASELINES], "results"),
    ],
    ids=["stability-map", "baselines"],
)
def test_json_stdout_is_the_document_alone_whatever_the_computation_prints(name, argv, key):
    done = subprocess.run(
        [sys.executable, "-c", NOISY, name, *argv], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert key in json.loads(done.stdout)
    for noise in NOISE:
        assert noise not in done.stdout and noise in done.stderr


def test_without_json_the_noise_stays_on_stdout():
    done = subprocess.run(
        [sys.executable, "-c", NOISY, "waterrunner._core:stability_map", *STABILITY_MAP],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert all(noise in done.stdout for noise in NOISE)


def test_in_process_json_stdout_parses_and_the_noise_goes_to_stderr(monkeypatch, capfd):
    import os

    real = _core.stability_map

    def noisy(*args):
        print("noise: print")
        os.write(1, b"noise: fd 1\n")
        return real(*args)

    monkeypatch.setattr(_core, "stability_map", noisy)
    assert main([*STABILITY_MAP, "--json"]) == 0
    out, err = capfd.readouterr()
    assert len(json.loads(out)["cells"]) == 2
    assert "noise" not in out and "noise: print" in err and "noise: fd 1" in err
    print("after")  # stdout is stdout again
    assert capfd.readouterr().out == "after\n"


def test_a_failing_json_command_restores_stdout_and_prints_no_document(capfd):
    with pytest.raises(RuntimeError), json_output():
        print("noise")
        raise RuntimeError
    print_json({"a": 1})  # outside: written at once
    out, err = capfd.readouterr()
    assert json.loads(out) == {"a": 1} and "noise" in err
