"""Reproduce the paper: ``python scripts/reproduce_paper.py [--out DIR] [--json FILE] [--markdown FILE]``.

A thin wrapper around ``rrrr-pin reproduce``. To regenerate the committed report::

    .venv/bin/python scripts/reproduce_paper.py --out docs/reproduction \
        --markdown docs/REPRODUCTION_TABLES.md --json docs/reproduction/results.json
"""

import sys

from rrrr_pin.cli import main

if __name__ == "__main__":
    sys.exit(main(["reproduce", *sys.argv[1:]]))
