"""The figures ask each task what it can draw: a point task's path in the path figure (its
lines the task's own), every task's error in the tracking-error figure."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from conftest import ELBOW_HELD
from matplotlib.backends.backend_agg import FigureCanvasAgg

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


@pytest.mark.parametrize("scale", [1.0, -9e5, 1e-9])
def test_the_labels_fit_the_fixed_margins(scale: float) -> None:
    """Every panel's tick and axis labels lie inside its figure and clear of the panel above,
    for a run's own values and for the same scaled to the widest plain tick labels (-9e5: six
    digits and a sign) or to an offset above the panel (1e-9)."""
    exp = build(parse_config(ELBOW_HELD, "two"))
    rec = exp.run()
    rec.q, rec.qdot = rec.q * scale, rec.qdot * scale
    rec.energy.torque = rec.energy.torque * scale
    runs = [("a", rec)]
    names = exp.robot.joint_names
    for fig in (plots.joint_angles(runs, names), plots.joint_velocities(runs, names),
                plots.torques(runs, names, exp.robot.effort_limit), plots.energy(runs),
                plots.tracking_error(runs)):
        renderer = FigureCanvasAgg(fig).get_renderer()
        boxes = [ax.get_tightbbox(renderer) for ax in fig.axes]
        for box in boxes:
            assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1
            assert fig.bbox.y0 <= box.y0 and box.y1 <= fig.bbox.y1
        for upper, lower in itertools.pairwise(boxes):
            assert lower.y1 <= upper.y0
