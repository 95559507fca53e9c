#!/usr/bin/env bash
# The wheel on its own, as a user gets it: build it against the lock file's pin and proxsuite
# (it then requires exactly those), install it into fresh environments outside the checkout,
# and use it there.
#   core: the solver alone: it imports and runs compiled, the commands name the extra they
#         miss, and it runs without;
#   all:  every extra, with a user's own constraint numpy<2.4: --version, the shipped
#         experiments, the README's Python examples, init and a run of the copied files.
# A build where no C++ compiler is found stops, saying what to install. Every other package at
# the lock file's version (PYTHON chooses the interpreter).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
python=${PYTHON:-python3}
lock="$root/requirements/py$("$python" -c 'import sys; print("%d%d" % sys.version_info[:2])').txt"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$python" -m venv "$work/build"
"$work/build/bin/python" -m pip install --quiet -c "$lock" -r requirements/build.txt
"$work/build/bin/python" -m pip wheel --quiet --no-deps --no-build-isolation \
    --wheel-dir "$work/dist" .
wheel=$(ls "$work"/dist/prrr_pin-*.whl)
echo "built $(basename "$wheel")"
# a file, not a pipe into grep -q: the metadata carries the README, longer than a pipe's buffer,
# and grep leaving early would fail unzip on SIGPIPE under pipefail
unzip -p "$wheel" '*.dist-info/METADATA' > "$work/METADATA"
for linked in pin proxsuite coal; do
    want="Requires-Dist: $linked==$(grep -i "^$linked==" "$lock" | cut -d= -f3)"
    if ! grep -qx "$want" "$work/METADATA"; then
        echo "the wheel should declare the release its core is built against: $want" >&2
        exit 1
    fi
done
echo "it requires the pin, proxsuite and coal it is built against"
# in a build folder of its own: the checkout's remembers the compiler it found
if CXX=/nonexistent/c++ "$work/build/bin/python" -m pip wheel --no-deps --no-build-isolation \
    -C build-dir="$work/plain-build" --wheel-dir "$work/plain" . > "$work/plain.log" 2>&1; then
    echo "a build without a C++ compiler should stop" >&2
    exit 1
fi
grep -m 1 -o "prrr_pin's core needs a C++17 compiler.*" "$work/plain.log"
cd "$work"  # from here on, no checkout in sight

install() {  # install ENV PACKAGE [CONSTRAINT FREED]: at the lock's versions, but for the
    local env=$1 package=$2 constraint=${3:-} freed=${4:-}  # FREED packages' (a user's own
    "$python" -m venv "$env"                                 # CONSTRAINT on them)
    grep -v -i -E "^(${freed:-\$})==" "$lock" > "$env.constraints"
    "$env/bin/python" -m pip install --quiet --upgrade pip
    "$env/bin/python" -m pip install --quiet -c "$env.constraints" "$package" $constraint
}

install core "$wheel"
core/bin/prrr-pin --version
core/bin/python - <<'PY'
import numpy as np
import prrr_pin
from prrr_pin import Analytic, DriftQP, FramePosition, KinematicState, Robot, StepProblem
from prrr_pin import paper_circle, prrr_urdf
arm = Robot.from_urdf(prrr_urdf())
state = KinematicState(arm).update(np.array([0.0, 0.5, -1.0, 0.8]))
ee = arm.frame_id("ee")
task = FramePosition("ee", ee, [0, 2], paper_circle(state.frame(ee)[0].translation[[0, 2]]))
e, J, ff = task.compute(state, task.reference(np.zeros(1)), 0)
problem = StepProblem(arm.nv, 2)
problem.J[:], problem.v[:] = J, ff
problem.W, problem.c = state.D, 0.5 * state.g
problem.lower, problem.upper = -arm.velocity_limit, arm.velocity_limit
for method in (Analytic(4, 2), DriftQP(4, 2)):
    result = method.solve(problem)
    assert result.status.name == "SOLVED", result.status
import pinocchio, sys
from prrr_pin import native
assert native.mismatch(native.built_for()) is None, native.built_for()
heavy = {"matplotlib", "meshcat", "yourdfpy", "trimesh", "example_robot_data"} & set(sys.modules)
assert not heavy, heavy
print(f"core: one step solved, the compiled core loads on pin {pinocchio.__version__}, no "
      "extra imported")
PY
if core/bin/prrr-pin run prrr:drift_corrected --out run --quiet 2> err.txt; then
    echo "core: a run with figures should have named the [viz] extra" >&2
    exit 1
fi
grep -q "pip install 'prrr_pin\[viz\]'" err.txt && cat err.txt
core/bin/prrr-pin run prrr:drift_corrected --out run --no-plots --no-replay
core/bin/prrr-pin validate prrr:drift_corrected
core/bin/prrr-pin validate prrr:ur5_circle 2> err.txt && exit 1
grep -q "prrr_pin\[robots\]" err.txt && cat err.txt
core/bin/prrr-pin bench 2> err.txt && exit 1
grep -q "bench runs from a prrr_pin checkout" err.txt && cat err.txt
echo "core environment: $(du -sm core | cut -f1) MB"

install all "$wheel[all]" "numpy<2.4" "numpy"
all/bin/prrr-pin --version
all/bin/python -c "import numpy; assert numpy.__version__ < '2.4', numpy.__version__"
all/bin/prrr-pin examples
all/bin/prrr-pin run prrr:drift_corrected --out run-all
all/bin/python - "$root/README.md" <<'PY'
import re, sys
for block in re.findall(r"```python\n(.*?)```", open(sys.argv[1]).read(), re.S):
    exec(compile(block, "README.md", "exec"), {})
PY
all/bin/prrr-pin init mine
all/bin/prrr-pin run mine/configs/case2_energy.yaml --out run-init --quiet
test -f run-init/replay.html && test -f run-init/plots/joint_angles.png
echo "all environment: $(du -sm all | cut -f1) MB"
echo "the wheel works outside the checkout"
