"""``python -m waterrunner.cli``: the same as ``waterrunner`` and ``python -m waterrunner``."""

from __future__ import annotations

import sys

from waterrunner.cli import main

if __name__ == "__main__":
    sys.exit(main())
