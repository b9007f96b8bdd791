"""``python -m waterrunner``: the ``waterrunner`` command line (:mod:`waterrunner.cli`)."""

from __future__ import annotations

import sys

from waterrunner.cli import main

if __name__ == "__main__":
    sys.exit(main())
