#!/usr/bin/env bash
# Install prrr_pin with its test extra into .venv (created if missing; PYTHON and VENV choose
# another interpreter and folder), at the versions of requirements/, Debian's chromium for the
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
source scripts/install.sh
install_prrr_pin "[test]"
venv="${VENV:-.venv}"
"$venv/bin/ruff" check prrr_pin tests scripts benchmarks examples docs
"$venv/bin/python" -m pytest "$@"
