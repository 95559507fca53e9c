"""Limits: the velocity box is the velocity bounds far from a position limit, narrows near it
and never crosses it; limits combine in order, the box never empty and the first limit always
holding. The box is the one the compiled step solves in: a method of the test's own, called
from that step, reads it and goes as fast up as it allows."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st

from prrr_pin.config import parse_config
from prrr_pin.experiment import build
from prrr_pin.robot import PositionLimits, Robot
from prrr_pin.step.limits import Limit, Limits
from prrr_pin.step.limits.acceleration import AccelerationLimit
from prrr_pin.step.limits.position import PositionLimit
from prrr_pin.step.limits.velocity import VelocityLimit
from prrr_pin.step.loop import simulate
from prrr_pin.step.objective import Objective
from prrr_pin.step.objective.kinetic import Kinetic
from prrr_pin.step.problem import Status, StepResult
from prrr_pin.step.tasks.frame_position import FramePosition

#: limits on joints 0 (the prismatic one) and 2 of the PRRR, none on 1 and 3
LIMITS = PositionLimits(
    q_index=np.array([0, 2]), v_index=np.array([0, 2]),
    lower=np.array([-1.0, -2.0]), upper=np.array([1.0, 2.0]),
)
VMAX = np.array([1.0, 2.0, 3.0, 4.0])
DT = 0.01
REST = np.zeros(4)


class Still:
    """The end effector held where it is (the task the step needs; the method ignores it)."""

    start = np.zeros(2)

    def sample(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros((len(t), 2)), np.zeros((len(t), 2))


class Upward:
    """A method of the test's own: qd = the box's upper side, each step's box kept."""

    name = "upward"

    def __init__(self) -> None:
        self.result, self.boxes = StepResult(), []

    def solve(self, problem):
        self.boxes.append((problem.lower.copy(), problem.upper.copy()))
        self.result.qdot = problem.upper
        self.result.status = Status.SOLVED
        return self.result


def boxes(prrr: Robot, limits: list, q0: np.ndarray, n: int = 1, dt: float = DT):
    """(each step's (lower, upper), the run) of ``n`` steps from q0 at rest, going up."""
    task = FramePosition("ee", prrr.frame_id("ee"), [0, 2], Still())
    method = Upward()
    rec = simulate(prrr, [task], Objective([Kinetic(1.0, "mass")]), Limits(limits, 4), method,
                   np.asarray(q0, float), dt, n)
    return method.boxes, rec


def velocity_and_position(gain: float = 0.5) -> list:
    return [VelocityLimit(-VMAX, VMAX), PositionLimit(LIMITS, 4, gain)]


def box_at(prrr: Robot, q, limits=None, dt: float = DT):
    return boxes(prrr, limits or velocity_and_position(), q, dt=dt)[0][0]


def test_far_from_limits_the_box_is_the_velocity_bounds(prrr: Robot) -> None:
    lower, upper = box_at(prrr, np.zeros(4))
    np.testing.assert_array_equal(lower, -VMAX)
    np.testing.assert_array_equal(upper, VMAX)


def test_near_a_limit_the_box_narrows_by_the_gain_rule(prrr: Robot) -> None:
    q = np.array([0.999, 5.0, -1.999, 0.0])  # joints 1 and 3 have no position limit
    lower, upper = box_at(prrr, q, velocity_and_position(gain=0.5))
    np.testing.assert_allclose(upper[0], 0.5 * 0.001 / DT)
    np.testing.assert_allclose(lower[2], -0.5 * 0.001 / DT)
    np.testing.assert_array_equal([lower[0], lower[1], upper[1], upper[2]], [-1.0, -2.0, 2.0, 3.0])


def test_pushing_into_a_limit_never_crosses_it(prrr: Robot) -> None:
    _, rec = boxes(prrr, velocity_and_position(), np.zeros(4), n=2000)
    assert rec.q[:, 0].max() <= 1.0 and rec.q[:, 2].max() <= 2.0
    np.testing.assert_allclose(rec.q[-1, [0, 2]], [1.0, 2.0], atol=1e-9)


def test_outside_a_limit_the_box_leads_back(prrr: Robot) -> None:
    lower, upper = box_at(prrr, np.array([1.5, 0.0, -3.0, 0.0]))
    assert lower[0] <= upper[0] < 0.0  # back down, at the speed limit
    assert upper[2] >= lower[2] > 0.0
    assert np.all(lower <= upper)


def test_a_change_of_step_rescales_the_position_bounds(prrr: Robot) -> None:
    q, limits = np.array([0.999, 0.0, 0.0, 0.0]), velocity_and_position(gain=1.0)
    assert box_at(prrr, q, limits, 0.01)[1][0] == pytest.approx(0.001 / 0.01)
    assert box_at(prrr, q, limits, 0.1)[1][0] == pytest.approx(0.001 / 0.1)


class Fixed(Limit):
    def __init__(self, lo: np.ndarray, hi: np.ndarray) -> None:
        self.lo, self.hi = lo, hi

    def bounds(self, q, qdot_previous, dt):
        return self.lo, self.hi


intervals = st.lists(st.tuples(st.floats(-5, 5), st.floats(0, 5)), min_size=4, max_size=4)


@settings(max_examples=100, deadline=None)
@given(first=intervals, second=intervals, third=intervals)
def test_limits_combine_in_order_into_a_box_that_is_never_empty(prrr, first, second,
                                                                 third) -> None:
    """Each limit's bounds clipped into the box of those before it: never empty, inside the
    first limit's, and the intersection wherever a limit overlaps the box so far."""
    parts = [Fixed(np.array([a for a, _ in p]), np.array([a + w for a, w in p]))
             for p in (first, second, third)]
    lower, upper = box_at(prrr, np.zeros(4), parts)
    assert np.all(lower <= upper)
    assert np.all(lower >= parts[0].lo) and np.all(upper <= parts[0].hi)
    low, high = parts[0].lo.copy(), parts[0].hi.copy()
    for part in parts[1:]:
        overlap = (part.lo <= high) & (part.hi >= low)
        new_low, new_high = np.clip(part.lo, low, high), np.clip(part.hi, low, high)
        np.testing.assert_array_equal(new_low[overlap], np.maximum(part.lo, low)[overlap])
        np.testing.assert_array_equal(new_high[overlap], np.minimum(part.hi, high)[overlap])
        low, high = new_low, new_high
    np.testing.assert_array_equal(lower, low)
    np.testing.assert_array_equal(upper, high)


def test_an_acceleration_limit_bounds_the_change_from_the_previous_step() -> None:
    far = PositionLimits(q_index=np.array([0]), v_index=np.array([0]), lower=np.array([-50.0]),
                         upper=np.array([50.0]))
    limit = AccelerationLimit(np.array([2.0, 4.0, 6.0]), far)
    lo, hi = limit.bounds(np.zeros(3), np.array([0.5, -1.0, 0.0]), DT)
    np.testing.assert_allclose(lo, [0.48, -1.04, -0.06])
    np.testing.assert_allclose(hi, [0.52, -0.96, 0.06])


def test_near_a_position_limit_the_acceleration_limit_brakes_in_time(prrr: Robot) -> None:
    """Pushed at full speed toward a limit: it brakes, never faster than qddot_max, and
    stops at the limit without crossing it (the velocity and position limits first)."""
    a = np.full(4, 5.0)
    limits = [*velocity_and_position(), AccelerationLimit(a, LIMITS)]
    _, rec = boxes(prrr, limits, np.array([-0.9, 0.0, 0.0, 0.0]), n=3000)
    change = np.diff(np.vstack([REST, rec.qdot]), axis=0)
    assert np.all(np.abs(change) <= a * DT * (1 + 1e-9) + 1e-12)
    assert np.all(rec.qdot_min <= rec.qdot_max)
    assert rec.q[:, 0].max() <= 1.0 and rec.q[:, 2].max() <= 2.0
    np.testing.assert_allclose(rec.q[-1, [0, 2]], [1.0, 2.0], atol=1e-3)
    np.testing.assert_allclose(rec.qdot[-1, [0, 2]], 0.0, atol=a[0] * DT)


def test_a_base_velocity_limit_holds_the_base_at_every_step() -> None:
    """The squat with its base allowed 3 cm/s (its squat asks 8.8): every step's base twist
    within the bounds, which it reaches, the feet still held (the contact rows are hard)."""
    raw = yaml.safe_load((ROOT / "configs" / "solo12_squat.yaml").read_text())
    raw["limits"][2] = {"type": "base_velocity", "linear": [1.0, 1.0, 0.03], "angular": 0.5}
    raw["trajectory"]["duration"] = 1.0
    exp = build(parse_config(raw, "slow base"))
    rec = exp.simulate()
    high = np.array([1.0, 1.0, 0.03, 0.5, 0.5, 0.5])
    np.testing.assert_array_equal(rec.qdot_max[:, :6], np.broadcast_to(high, (rec.n_steps, 6)))
    assert (np.abs(rec.qdot[:, :6]) <= high + 1e-9).all()
    assert np.abs(rec.qdot[:, 2]).max() == pytest.approx(0.03, abs=1e-9)
    assert np.isinf(rec.qdot_max[:, 6:]).sum() == 0  # the joints keep their own limits
