#!/usr/bin/env python3
"""Solve the arm's IK from a checkout: the same as `rrrr-pin solve ...` (see --help)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rrrr_pin.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["solve", *sys.argv[1:]]))
