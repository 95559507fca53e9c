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


def _power(label: str) -> float:
    """A tick label of the form 10⁻⁵ or 3×10⁻⁵ read back as a number."""
    coefficient, _, power = label.rpartition("\N{MULTIPLICATION SIGN}")
    assert power.startswith("10"), label
    exponent = int(power[2:].translate(str.maketrans("⁻⁰¹²³⁴⁵⁶⁷⁸⁹", "-0123456789")))
    return float(coefficient or 1) * 10.0**exponent


@pytest.mark.parametrize(("low", "high", "with_coefficient"), [(1e-12, 1e-2, False),
                                                               (2e-5, 6e-5, True)])
def test_the_log_axes_label_their_ticks_as_powers_of_ten(low, high, with_coefficient) -> None:
    """The tracking error's log axis, over ten decades and within one: each label in view, in
    plain text (no mathtext), reads back as its tick's value; within a decade the ticks between
    powers of ten are labelled too (3×10⁻⁵)."""
    exp = build(parse_config(ELBOW_HELD, "two"))
    rec = exp.run()
    rows = rec.tasks[0][1]
    rec.task_error[:] = 0.0
    rec.task_error[:, rows.start] = np.geomspace(low, high, len(rec.t))
    rec.tasks = rec.tasks[:1]
    figure = plots.tracking_error([("a", rec)])
    FigureCanvasAgg(figure).draw()
    axis = figure.axes[0].yaxis
    lo, hi = axis.get_view_interval()
    labelled = [(tick.get_loc(), tick.label1.get_text())
                for tick in (*axis.get_major_ticks(), *axis.get_minor_ticks())
                if tick.label1.get_text() and lo <= tick.get_loc() <= hi]
    assert len(labelled) >= 2
    for value, label in labelled:
        assert "$" not in label
        assert _power(label) == pytest.approx(value, rel=1e-9)
    assert any("\N{MULTIPLICATION SIGN}" in label for _, label in labelled) == with_coefficient
