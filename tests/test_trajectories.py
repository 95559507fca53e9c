"""Desired trajectories: positions and velocities consistent, the paper's circle as in ERRATA."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from prrr_pin.errors import ConfigError
from prrr_pin.step.trajectories.circle import Circle, paper_circle
from prrr_pin.step.trajectories.line import Line
from prrr_pin.step.trajectories.orientation import Orientation, rpy_matrix
from prrr_pin.step.trajectories.sine import Sine, SineOptions

START = np.array([2.15, 0.27])


def assert_velocity_is_derivative(traj, t: np.ndarray, h: float = 1e-6) -> None:
    xp, _ = traj.sample(t + h)
    xm, _ = traj.sample(t - h)
    _, xdot = traj.sample(t)
    np.testing.assert_allclose(xdot, (xp - xm) / (2 * h), atol=1e-6)


def test_paper_circle_is_the_papers_command() -> None:
    t = np.linspace(0, 2 * np.pi, 50)
    x_des, xdot_des = paper_circle(START).sample(t)
    np.testing.assert_allclose(xdot_des, np.column_stack([-np.cos(t), -np.sin(t)]), atol=1e-12)
    np.testing.assert_allclose(
        x_des, START + np.column_stack([-np.sin(t), np.cos(t) - 1.0]), atol=1e-12
    )


@settings(max_examples=40, deadline=None)
@given(
    radius=st.floats(0.05, 2.0),
    omega=st.floats(-3.0, 3.0),
    phase=st.floats(-np.pi, np.pi),
    plane=st.sampled_from([(0, 1), (1, 2), (2, 0)]),
)
def test_circle_starts_at_start_and_keeps_its_radius(radius, omega, phase, plane) -> None:
    start = np.array([0.3, -0.2, 0.5])
    circle = Circle(start, radius, omega, phase, plane)
    t = np.linspace(0.0, 4.0, 33)
    x_des, xdot_des = circle.sample(t)
    np.testing.assert_allclose(x_des[0], start, atol=1e-12)
    centre = start.copy()
    centre[list(plane)] -= radius * np.array([np.cos(phase), np.sin(phase)])
    np.testing.assert_allclose(np.linalg.norm(x_des - centre, axis=1), radius, rtol=1e-9)
    other = [i for i in range(3) if i not in plane]
    np.testing.assert_array_equal(x_des[:, other], np.tile(start[other], (t.size, 1)))
    np.testing.assert_allclose(np.linalg.norm(xdot_des, axis=1), radius * abs(omega), atol=1e-9)
    assert_velocity_is_derivative(circle, t)


def test_line_moves_smoothly_from_start_to_goal_and_holds() -> None:
    goal = np.array([1.0, -0.5])
    line = Line(START, goal, duration=2.0)
    t = np.array([0.0, 1.0, 2.0, 3.0])
    x_des, xdot_des = line.sample(t)
    np.testing.assert_allclose(x_des[0], START)
    np.testing.assert_allclose(x_des[1], 0.5 * (START + goal))
    np.testing.assert_allclose(x_des[2:], [goal, goal])
    np.testing.assert_allclose(xdot_des[[0, 2, 3]], 0.0, atol=1e-15)
    peak = 30 / 16 / 2.0  # s'(1/2) / T of the minimum-jerk law
    np.testing.assert_allclose(xdot_des[1], peak * (goal - START))
    assert_velocity_is_derivative(line, np.linspace(0.01, 1.99, 40))


def test_orientation_goes_from_start_to_goal_with_its_angular_velocity() -> None:
    start = Rotation.from_euler("xyz", [0.1, -0.4, 0.3]).as_matrix()
    goal = rpy_matrix([0.6, 0.2, -0.5])
    np.testing.assert_allclose(goal, Rotation.from_euler("xyz", [0.6, 0.2, -0.5]).as_matrix())
    traj = Orientation(start, goal, duration=2.0)
    t = np.linspace(0.0, 3.0, 31)
    R, w = traj.sample(t)
    np.testing.assert_allclose(R[0], start, atol=1e-12)
    np.testing.assert_allclose(R[-1], goal, atol=1e-12)  # reached at 2 s, then held
    np.testing.assert_allclose(w[t >= 2.0], 0.0, atol=1e-12)
    np.testing.assert_allclose(w[0], 0.0, atol=1e-12)  # minimum jerk: starts at rest
    h = 1e-6  # w is the angular velocity in R's own axes: R^T dR/dt = [w]x
    Rp, Rm = traj.sample(t + h)[0], traj.sample(t - h)[0]
    skew = np.einsum("nji,njk->nik", R, (Rp - Rm) / (2 * h))
    np.testing.assert_allclose(np.stack([skew[:, 2, 1], skew[:, 0, 2], skew[:, 1, 0]], 1), w,
                               atol=1e-6)


def test_held_orientation_stays_put() -> None:
    start = Rotation.from_euler("xyz", [0.1, -0.4, 0.3]).as_matrix()
    R, w = Orientation(start, start).sample(np.linspace(0, 5, 11))
    np.testing.assert_allclose(R, np.broadcast_to(start, R.shape), atol=1e-12)
    np.testing.assert_array_equal(w, 0.0)


def test_a_sine_starts_at_rest_reaches_its_amplitude_and_comes_back() -> None:
    amplitude = np.array([0.0, -0.05, 0.02])
    sine = Sine(np.array([0.1, 0.2, 0.3]), amplitude, period=2.0)
    t = np.array([0.0, 1.0, 2.0, 3.0])
    x, xdot = sine.sample(t)
    np.testing.assert_allclose(x, [sine.start, sine.start + amplitude, sine.start,
                                   sine.start + amplitude], atol=1e-15)
    np.testing.assert_allclose(xdot, 0.0, atol=1e-15)  # at rest at each turn and at the start
    assert_velocity_is_derivative(sine, np.linspace(0.1, 3.9, 20))
    with pytest.raises(ConfigError, match=r"trajectory\.amplitude: 2 values, the task needs 3"):
        SineOptions(type="sine", amplitude=[0.0, 0.1]).build(sine.start, ["x", "y", "z"])
