"""Reproductions of the paper's figures (Park & Sitti, compliant footpad).

Each reproduction is one module with one entry point that writes PNG figures, the CSV data behind
them and a ``report.md`` comparing the paper's statements with our numbers, and returns a
JSON-serialisable manifest:

- :func:`waterrunner.paper.ground.reproduce_ground` — ground locomotion, Figs. 4 and 6–9.

The command line exposes them as ``waterrunner paper <name>`` (``waterrunner paper ground``).
"""

from __future__ import annotations

from waterrunner.paper.ground import reproduce_ground

__all__ = ["reproduce_ground"]
