"""``python -m graspopt`` and the ``graspopt`` console script."""

from __future__ import annotations

import sys

from .interface.cli import main

if __name__ == "__main__":
    sys.exit(main())
