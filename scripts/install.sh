#!/usr/bin/env bash
# Create the virtual environment VENV (default .venv) with PYTHON (default python3) if missing,
# and install prrr_pin into it, editable, with the extras given (e.g. "[test]"), every
# package at the version this repository tested on that Python: requirements/pyXY.txt, used
# as constraints so that only what is asked for is installed. The compiled core is built
# without isolation, against that lock's pin and proxsuite (requirements/build.txt). Sourced by
# paper.sh and test.sh.
install_prrr_pin() {
    local extras="$1" venv="${VENV:-.venv}" python="${PYTHON:-python3}"
    local lock
    lock="requirements/py$("$python" -c 'import sys; print("%d%d" % sys.version_info[:2])').txt"
    if [ ! -f "$lock" ]; then
        echo "no lock file $lock for $("$python" --version): tested are $(ls requirements)" >&2
        return 2
    fi
    "$python" -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --upgrade pip
    "$venv/bin/python" -m pip install --quiet -c "$lock" -r requirements/build.txt
    "$venv/bin/python" -m pip install --quiet --no-build-isolation -c "$lock" -e ".$extras"
}
