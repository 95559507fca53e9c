"""Every script in examples/ runs from a folder of its own and prints what it claims; the
notebook executes cell by cell, its figure and replay shown inline."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import nbformat
from conftest import ROOT
from nbclient import NotebookClient

EXAMPLES = ROOT / "examples"


def run(script: str, *args: str, cwd: Path) -> str:
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_every_example_is_tested() -> None:
    tested = re.findall(r'run\("(\w+\.py)"', Path(__file__).read_text())
    assert sorted(tested) == sorted(p.name for p in EXAMPLES.glob("*.py"))


def test_own_loop_keeps_its_rate_and_tracks_the_target(tmp_path) -> None:
    out = run("own_loop.py", "--rate", "100", "--duration", "1", cwd=tmp_path)
    ticks, late = re.search(r"(\d+) ticks at 100 Hz: (\d+) late", out).groups()
    assert int(ticks) == 100 and int(late) < 50  # a loaded CI machine may miss a few
    assert float(re.search(r"tracking error: max ([\d.e-]+) m", out).group(1)) < 0.01


def test_waypoints_are_reached(tmp_path) -> None:
    out = run("waypoints.py", "--segment-time", "1.0", cwd=tmp_path)
    reached = [float(x) for x in re.findall(r"reached within ([\d.e-]+) m", out)]
    assert len(reached) == 3 and max(reached) < 0.02
    assert re.search(r"3000 steps \(3000 solved, 0 failed\)", out)


def test_a_floor_of_your_own_holds_the_hand_inside_the_compiled_loop(tmp_path) -> None:
    """The circle dips 0.5 m below the floor: the hand stays on it (the damper's row keeps z
    at or above it), every step solved."""
    out = run("own_limit.py", "--depth", "1.5", cwd=tmp_path)
    floor, dip, lowest = map(float, re.search(
        r"floor at ([-\d.]+) m, the circle dips to ([-\d.]+) m: the hand's lowest height "
        r"([-\d.]+) m", out).groups())
    assert dip < floor - 0.4 and floor - 1e-9 <= lowest < floor + 1e-3
    assert "6283 steps (6283 solved, 0 failed)" in out
    assert "as a limits entry of an experiment: the same run" in out  # registered, in a config


def test_the_panda_example_writes_a_run_that_replays(tmp_path) -> None:
    out = run("panda_pose.py", "--out", "panda", cwd=tmp_path)
    position, angle = map(float, re.search(
        r"position error max ([\d.e-]+) m, orientation error max ([\d.e-]+) rad", out).groups())
    assert position < 0.01 and angle < 0.01
    from prrr_pin.app.outputs import recorded

    assert recorded(tmp_path / "panda").robot.nv == 7
    assert (tmp_path / "panda" / "replay.html").is_file()


def test_compare_energy_shows_what_case_2_costs(tmp_path) -> None:
    rows = {line[:30].strip(): line[30:].split()
            for line in run("compare_energy.py", cwd=tmp_path).splitlines()[1:]}
    case1, case2 = map(float, rows["kinetic integral [J s]"])
    assert case1 < case2  # the README's table: 10.9 against 13.1
    assert float(rows["start jump [rad/s or m/s]"][1]) > 10.0


def test_the_notebook_runs_and_shows_its_figure_and_replay(tmp_path) -> None:
    notebook = nbformat.read(EXAMPLES / "tour.ipynb", as_version=4)
    NotebookClient(notebook, timeout=300, kernel_name="python3",
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert sum("image/png" in o.get("data", {}) for o in outputs) == 2  # the plot, the figure
    assert any("<iframe srcdoc=" in o.get("data", {}).get("text/html", "") for o in outputs)
    assert (tmp_path / "results" / "notebook" / "summary.json").is_file()
