"""The velocity box: no effect far from a position limit, narrowing near it, never crossing."""

from __future__ import annotations

import numpy as np

from prrr_pin.limits import VelocityBox
from prrr_pin.model import PositionLimits

LIMITS = PositionLimits(
    q_index=np.array([0, 2]), v_index=np.array([0, 2]),
    lower=np.array([-1.0, -2.0]), upper=np.array([1.0, 2.0]),
)
VMAX = np.array([1.0, 2.0, 3.0])
DT = 0.01


def test_far_from_limits_the_box_is_the_velocity_bounds() -> None:
    box = VelocityBox(-VMAX, VMAX, DT, LIMITS)
    lower, upper = box.update(np.zeros(3))
    np.testing.assert_array_equal(lower, -VMAX)
    np.testing.assert_array_equal(upper, VMAX)


def test_near_a_limit_the_box_narrows_by_the_gain_rule() -> None:
    box = VelocityBox(-VMAX, VMAX, DT, LIMITS, gain=0.5)
    q = np.array([0.999, 5.0, -1.999])  # joint 1 has no position limit
    lower, upper = box.update(q)
    np.testing.assert_allclose(upper[0], 0.5 * 0.001 / DT)
    np.testing.assert_allclose(lower[2], -0.5 * 0.001 / DT)
    np.testing.assert_array_equal([lower[0], lower[1], upper[1], upper[2]], [-1.0, -2.0, 2.0, 3.0])


def test_pushing_into_a_limit_never_crosses_it() -> None:
    box = VelocityBox(-VMAX, VMAX, DT, LIMITS)
    q = np.zeros(3)
    for _ in range(2000):
        _, upper = box.update(q)
        q = q + upper * DT
        assert q[0] <= 1.0 and q[2] <= 2.0
    np.testing.assert_allclose(q[[0, 2]], [1.0, 2.0], atol=1e-9)


def test_outside_a_limit_the_box_leads_back() -> None:
    box = VelocityBox(-VMAX, VMAX, DT, LIMITS)
    lower, upper = box.update(np.array([1.5, 0.0, -3.0]))
    assert lower[0] <= upper[0] < 0.0  # back down, at the speed limit
    assert upper[2] >= lower[2] > 0.0
    assert np.all(lower <= upper)


def test_without_position_limits_the_box_is_constant() -> None:
    box = VelocityBox(-VMAX, VMAX, DT, None)
    _, upper = box.update(np.array([100.0, 0.0, 0.0]))
    np.testing.assert_array_equal(upper, VMAX)
