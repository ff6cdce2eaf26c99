#!/usr/bin/env bash
# Build the wheel, install it (with its dependencies) into a fresh venv, and use it from a
# folder outside the checkout: the URDF is package data inside the installed package, and
# `rrrr-pin --version` and `rrrr-pin solve 1.5 -1 2.5 --json` work.
#
# Usage: scripts/check_wheel.sh            (PYTHON=python3.12 scripts/check_wheel.sh for another one)
# The checkout is copied first, so the build leaves nothing (build/, *.egg-info) in it.
set -euo pipefail

PYTHON=${PYTHON:-python3}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/rrrr-pin-wheel.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

echo "== copying the checkout to $WORK/src"
mkdir -p "$WORK/src"
tar -C "$ROOT" --exclude=./.git --exclude=./.venv --exclude=./build --exclude=./dist \
    --exclude='*.egg-info' --exclude=__pycache__ --exclude=.ruff_cache --exclude=.hypothesis \
    --exclude=.pytest_cache -cf - . | tar -C "$WORK/src" -xf -

echo "== pip wheel . --no-deps"
"$PYTHON" -m pip wheel --quiet --no-deps -w "$WORK/dist" "$WORK/src"
WHEEL=$(ls "$WORK"/dist/rrrr_pin-*.whl)
echo "built $(basename "$WHEEL")"
"$PYTHON" -m zipfile -l "$WHEEL" | grep -E "rrrr_pin/robot/data/rrrr.urdf" >/dev/null \
    || { echo "error: the wheel holds no rrrr_pin/robot/data/rrrr.urdf" >&2; exit 1; }

echo "== fresh venv, pip install the wheel (with its dependencies)"
"$PYTHON" -m venv "$WORK/venv"
"$WORK/venv/bin/python" -m pip install --quiet --upgrade pip
"$WORK/venv/bin/python" -m pip install --quiet "$WHEEL"

echo "== from a folder outside the checkout"
mkdir -p "$WORK/elsewhere"
cd "$WORK/elsewhere"
"$WORK/venv/bin/python" - "$ROOT" <<'EOF'
import sys
from pathlib import Path

import rrrr_pin

checkout = Path(sys.argv[1]).resolve()
package = Path(rrrr_pin.__file__).resolve().parent
urdf = Path(rrrr_pin.DEFAULT_URDF).resolve()
assert urdf.is_file(), f"DEFAULT_URDF {urdf} is not a file"
assert urdf.is_relative_to(package), f"DEFAULT_URDF {urdf} is not inside the installed package {package}"
assert not package.is_relative_to(checkout), f"rrrr_pin was imported from the checkout ({package})"
robot = rrrr_pin.load()
assert robot.source == str(rrrr_pin.DEFAULT_URDF), robot.source
print(f"rrrr_pin {rrrr_pin.__version__} from {package}")
print(f"DEFAULT_URDF {urdf} (inside the package)")
print(repr(robot))
EOF

version=$("$WORK/venv/bin/rrrr-pin" --version)
echo "rrrr-pin --version: $version"
expected="rrrr-pin $("$WORK/venv/bin/python" -c 'import rrrr_pin; print(rrrr_pin.__version__)')"
[ "$version" = "$expected" ] || { echo "error: expected '$expected'" >&2; exit 1; }

echo "rrrr-pin solve 1.5 -1 2.5 --json:"
"$WORK/venv/bin/rrrr-pin" solve 1.5 -1 2.5 --json | tee "$WORK/solve.json"
"$WORK/venv/bin/python" - "$WORK/solve.json" <<'EOF'
import json
import sys

with open(sys.argv[1], encoding="utf-8") as handle:
    result = json.loads(handle.read().splitlines()[-1])
assert result["converged"] is True and result["position_error"] < 1e-9, result
assert result["target"] == [1.5, -1.0, 2.5], result
EOF
echo "== the wheel installs and works"
