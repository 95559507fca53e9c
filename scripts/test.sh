#!/usr/bin/env bash
# Install prrr_pin with its test extra into .venv (created if missing), Debian's chromium for the
# browser tests (as root, when it is missing), and run the checks.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v chromium >/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null
    else
        echo "chromium not found: the browser tests will be skipped (apt-get install chromium)"
    fi
fi
python3 -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e ".[test]"
.venv/bin/ruff check prrr_pin tests scripts benchmarks
.venv/bin/python -m pytest "$@"
