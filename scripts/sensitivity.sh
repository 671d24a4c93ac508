#!/usr/bin/env bash
# Paper B reproduction mode under the newest casadi (issue 3, section 3). Not part of CI.
# Creates a scratch venv (default /tmp/cbfkit-sensitivity-venv, override with SENS_VENV),
# installs the newest casadi + numpy from the registry and cbfkit without its deps, runs
# the 16 published rows and writes cbfkit/data/lian_sensitivity_casadi<version>.csv (package data, read by chapter 2).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${SENS_VENV:-/tmp/cbfkit-sensitivity-venv}"
PY="${PYTHON:-python3}"
test -x "$VENV/bin/python" || "$PY" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null
# newest casadi on the registry (pip index lists the versions, newest first)
CASADI_VERSION="${CASADI_VERSION:-$("$VENV/bin/python" -m pip index versions casadi 2>/dev/null \
  | sed -n 's/^casadi (\(.*\))$/\1/p')}"
echo "casadi version under test: ${CASADI_VERSION:?could not determine the newest casadi}"
"$VENV/bin/python" -m pip install -q "casadi==${CASADI_VERSION}" numpy
# build from a scratch copy so nothing (build/, *.egg-info) is written into the work tree
SRC="$(mktemp -d)"
cp -r "$ROOT/cbfkit" "$ROOT/pyproject.toml" "$SRC"/
test -f "$ROOT/README.md" && cp "$ROOT/README.md" "$SRC"/
"$VENV/bin/python" -m pip install -q --no-deps --force-reinstall "$SRC"
rm -rf "$SRC"
mkdir -p "$ROOT/cbfkit/data"
cd /tmp   # import the installed cbfkit, not the work tree
"$VENV/bin/python" "$ROOT/scripts/sensitivity.py" \
  --csv "$ROOT/cbfkit/data/lian_sensitivity_casadi${CASADI_VERSION}.csv"
