#!/usr/bin/env python3
"""Solve a Cartesian path from a checkout: the same as `rrrr-pin path ...` (see --help)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rrrr_pin.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["path", *sys.argv[1:]]))
