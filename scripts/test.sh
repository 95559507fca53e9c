#!/usr/bin/env bash
# Install prrr_pin with its test extra into .venv (created if missing) and run the checks.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e ".[test]"
.venv/bin/ruff check prrr_pin tests scripts
.venv/bin/python -m pytest "$@"
