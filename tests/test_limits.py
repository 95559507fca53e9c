"""Limits: the velocity box is the velocity bounds far from a position limit, narrows near it
and never crosses it; limits combine in order, the box never empty and the first limit always
holding."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prrr_pin.limits import Limit, Limits
from prrr_pin.limits.position import PositionLimit
from prrr_pin.limits.velocity import VelocityLimit
from prrr_pin.robot import PositionLimits

LIMITS = PositionLimits(
    q_index=np.array([0, 2]), v_index=np.array([0, 2]),
    lower=np.array([-1.0, -2.0]), upper=np.array([1.0, 2.0]),
)
VMAX = np.array([1.0, 2.0, 3.0])
DT = 0.01
REST = np.zeros(3)


def velocity_and_position(gain: float = 0.5) -> Limits:
    return Limits([VelocityLimit(-VMAX, VMAX), PositionLimit(LIMITS, 3, gain)], 3)


def test_far_from_limits_the_box_is_the_velocity_bounds() -> None:
    lower, upper = velocity_and_position().box(np.zeros(3), REST, DT)
    np.testing.assert_array_equal(lower, -VMAX)
    np.testing.assert_array_equal(upper, VMAX)


def test_near_a_limit_the_box_narrows_by_the_gain_rule() -> None:
    q = np.array([0.999, 5.0, -1.999])  # joint 1 has no position limit
    lower, upper = velocity_and_position(gain=0.5).box(q, REST, DT)
    np.testing.assert_allclose(upper[0], 0.5 * 0.001 / DT)
    np.testing.assert_allclose(lower[2], -0.5 * 0.001 / DT)
    np.testing.assert_array_equal([lower[0], lower[1], upper[1], upper[2]], [-1.0, -2.0, 2.0, 3.0])


def test_pushing_into_a_limit_never_crosses_it() -> None:
    limits, q = velocity_and_position(), np.zeros(3)
    for _ in range(2000):
        _, upper = limits.box(q, REST, DT)
        q = q + upper * DT
        assert q[0] <= 1.0 and q[2] <= 2.0
    np.testing.assert_allclose(q[[0, 2]], [1.0, 2.0], atol=1e-9)


def test_outside_a_limit_the_box_leads_back() -> None:
    lower, upper = velocity_and_position().box(np.array([1.5, 0.0, -3.0]), REST, DT)
    assert lower[0] <= upper[0] < 0.0  # back down, at the speed limit
    assert upper[2] >= lower[2] > 0.0
    assert np.all(lower <= upper)


def test_a_change_of_step_rescales_the_position_bounds() -> None:
    limits, q = velocity_and_position(gain=1.0), np.array([0.999, 0.0, 0.0])
    assert limits.box(q, REST, 0.01)[1][0] == pytest.approx(0.001 / 0.01)
    assert limits.box(q, REST, 0.1)[1][0] == pytest.approx(0.001 / 0.1)


class Fixed(Limit):
    def __init__(self, lo: np.ndarray, hi: np.ndarray) -> None:
        self.lo, self.hi = lo, hi

    def bounds(self, q, qdot_previous, dt):
        return self.lo, self.hi


intervals = st.lists(st.tuples(st.floats(-5, 5), st.floats(0, 5)), min_size=3, max_size=3)


@settings(max_examples=100, deadline=None)
@given(first=intervals, second=intervals, third=intervals)
def test_limits_combine_in_order_into_a_box_that_is_never_empty(first, second, third) -> None:
    """Each limit's bounds clipped into the box of those before it: never empty, inside the
    first limit's, and the intersection wherever a limit overlaps the box so far."""
    parts = [Fixed(np.array([a for a, _ in p]), np.array([a + w for a, w in p]))
             for p in (first, second, third)]
    lower, upper = Limits(parts, 3).box(np.zeros(3), REST, DT)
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
    from prrr_pin.limits.acceleration import AccelerationLimit

    far = PositionLimits(q_index=np.array([0]), v_index=np.array([0]), lower=np.array([-50.0]),
                         upper=np.array([50.0]))
    limit = AccelerationLimit(np.array([2.0, 4.0, 6.0]), far)
    lo, hi = limit.bounds(np.zeros(3), np.array([0.5, -1.0, 0.0]), DT)
    np.testing.assert_allclose(lo, [0.48, -1.04, -0.06])
    np.testing.assert_allclose(hi, [0.52, -0.96, 0.06])


def test_near_a_position_limit_the_acceleration_limit_brakes_in_time() -> None:
    """Pushed at full speed toward a limit: it brakes, never faster than qddot_max, and
    stops at the limit without crossing it (the velocity and position limits first)."""
    from prrr_pin.limits.acceleration import AccelerationLimit

    a = np.array([5.0, 5.0, 5.0])
    limits = Limits([VelocityLimit(-VMAX, VMAX), PositionLimit(LIMITS, 3),
                     AccelerationLimit(a, LIMITS)], 3)
    q, qdot = np.array([-0.9, 0.0, 0.0]), np.zeros(3)
    for _ in range(3000):
        lower, upper = limits.box(q, qdot, DT)
        assert np.all(lower <= upper)
        new = upper.copy()  # as fast as the box lets it go up
        assert np.all(np.abs(new - qdot) <= a * DT * (1 + 1e-9) + 1e-12)
        qdot, q = new, q + new * DT
        assert q[0] <= 1.0 and q[2] <= 2.0
    np.testing.assert_allclose(q[[0, 2]], [1.0, 2.0], atol=1e-3)
    np.testing.assert_allclose(qdot[[0, 2]], 0.0, atol=a[0] * DT)
