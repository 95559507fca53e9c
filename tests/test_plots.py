"""The figures ask each task what it can draw: a point task's path in the path figure (its
lines the task's own), every task's error in the tracking-error figure."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from conftest import ELBOW_HELD

from prrr_pin.app import plots
from prrr_pin.app.outputs import save_plots
from prrr_pin.config import parse_config
from prrr_pin.experiment import build
from prrr_pin.step.paths import poses_along, task_paths


def test_the_path_figure_draws_every_point_task() -> None:
    """Two point tasks, two runs: a desired line per task, an actual line per run and task,
    each the task's path (:func:`prrr_pin.step.paths.task_paths`) in the x-z plane where the circle
    moves."""
    exp = build(parse_config(ELBOW_HELD, "two"))
    rec = exp.run()
    steps = np.arange(rec.t.size)
    paths = task_paths(rec, poses_along(exp.robot), steps)
    figure = plots.path([("a", paths), ("b", paths)])
    ax = figure.axes[0]
    lines = {line.get_label(): line for line in ax.lines}
    elbow = "the position of frame 'link2'"
    assert set(lines) == {"desired: the position of frame 'ee'", f"desired: {elbow}",
                          "a: the position of frame 'ee'", f"a: {elbow}",
                          "b: the position of frame 'ee'", f"b: {elbow}", "start"}
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "z [m]")
    np.testing.assert_array_equal(lines[f"a: {elbow}"].get_ydata(), paths[1].actual[:, 2])
    np.testing.assert_array_equal(lines[f"desired: {elbow}"].get_ydata(), paths[1].desired[:, 2])


def test_a_run_without_a_point_task_has_no_path_figure(tmp_path: Path) -> None:
    config = ELBOW_HELD | {"tasks": [{"type": "frame_orientation", "frame": "ee"}],
                           "trajectory": {"type": "paper_circle", "duration": 0.05}}
    exp = build(parse_config(config, "turn"))
    save_plots(tmp_path, exp, [("turn", exp.run())])
    written = {path.stem for path in tmp_path.glob("*.png")}
    assert "path" not in written and {"tracking_error", "joint_angles"} <= written
