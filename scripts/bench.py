#!/usr/bin/env python3
"""The benchmark from a checkout: the same as `rrrr-pin bench [--quick] [--json FILE]`."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rrrr_pin.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
