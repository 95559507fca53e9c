"""The kinematic state against oracles that share no code with it: D(q) from the links'
Jacobians and g(q) as the gradient of the potential energy, both from yourdfpy."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import Q_START
from oracles import Robot, gravity, mass_matrix

from prrr_pin.robot import Robot as Model
from prrr_pin.step.state import KinematicState


@pytest.mark.parametrize("seed", range(3))
def test_mass_matrix_matches_the_links_jacobians(robot: Robot, seed: int) -> None:
    q = robot.random_q(np.random.default_rng(seed))
    D = KinematicState(robot.model).update(q).D
    np.testing.assert_allclose(D, mass_matrix(robot, q), atol=1e-6)
    np.testing.assert_array_equal(D, D.T)
    assert np.linalg.eigvalsh(D)[0] > 0


@pytest.mark.parametrize("seed", range(3))
def test_gravity_is_the_gradient_of_potential_energy(robot: Robot, seed: int) -> None:
    q = robot.random_q(np.random.default_rng(seed))
    np.testing.assert_allclose(KinematicState(robot.model).update(q).g, gravity(robot, q),
                               atol=1e-6)


def test_prrr_carriage_feels_no_gravity(prrr: Model) -> None:
    assert KinematicState(prrr).update(Q_START).g[0] == pytest.approx(0.0, abs=1e-12)


def test_terms_do_not_alias_between_updates(prrr: Model) -> None:
    state = KinematicState(prrr).update(Q_START)
    placement, J6 = state.frame(prrr.frame_id("ee"))
    kept = [state.D, state.g, J6, placement.translation.copy()]
    copies = [a.copy() for a in kept]
    state.update(Q_START + 0.3)
    state.frame(prrr.frame_id("ee"))
    for a, b in zip(kept, copies, strict=True):
        np.testing.assert_array_equal(a, b)


def test_a_frame_follows_its_update(prrr: Model) -> None:
    """Asked twice in one update, a frame gives the same pose and Jacobian; after the next,
    the new configuration's, as the robot's own forward kinematics places it."""
    state, ee = KinematicState(prrr).update(Q_START), prrr.frame_id("ee")
    (pose, J6), (again, J6_again) = state.frame(ee), state.frame(ee)
    np.testing.assert_array_equal(pose.translation, again.translation)
    np.testing.assert_array_equal(J6, J6_again)
    state.update(Q_START + 0.1)
    moved = state.frame(ee)[0]
    np.testing.assert_allclose(moved.translation, prrr.frame_pose(Q_START + 0.1, ee)[:3, 3],
                               atol=1e-15)
    assert not np.allclose(moved.translation, pose.translation)
